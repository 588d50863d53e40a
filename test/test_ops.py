"""The two namespaces that the guidance, control and fuzzy code are written against compute the
same functions: one vehicle in floats, many in arrays."""
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_fsmc.core.ops import ArrayOps, ScalarOps, ops_of

finite = st.floats(-1e6, 1e6, allow_nan=False)
column = st.lists(finite, min_size=1, max_size=8)


@settings(max_examples=200, deadline=None)
@given(xs=column, ys=column, flags=st.lists(st.booleans(), min_size=8, max_size=8))
def test_scalar_and_array_operations_agree_elementwise(xs, ys, flags):
    n = min(len(xs), len(ys))
    x, y, c = np.array(xs[:n]), np.array(ys[:n]), np.array(flags[:n])
    lo, hi = -abs(y) - 1.0, abs(y) + 1.0
    per = {
        "where": (ArrayOps.where(c, x, y), [ScalarOps.where(ci, xi, yi) for ci, xi, yi in zip(c, xs, ys)]),
        "sign": (ArrayOps.sign(x), [ScalarOps.sign(xi) for xi in xs[:n]]),
        "clip": (ArrayOps.clip(x, lo, hi), [ScalarOps.clip(xi, a, b) for xi, a, b in zip(xs, lo, hi)]),
        "maxn": (ArrayOps.maxn([x, y]), [ScalarOps.maxn([xi, yi]) for xi, yi in zip(xs, ys)]),
        "minn": (ArrayOps.minn([x, y]), [ScalarOps.minn([xi, yi]) for xi, yi in zip(xs, ys)]),
        "not_": (ArrayOps.not_(c), [ScalarOps.not_(bool(ci)) for ci in c]),
        "tanh": (ArrayOps.tanh(x / 1e5), [ScalarOps.tanh(xi / 1e5) for xi in xs[:n]]),
    }
    for name, (arr, scal) in per.items():
        np.testing.assert_allclose(arr, scal, rtol=1e-15, atol=0, err_msg=name)


@settings(max_examples=200, deadline=None)
@given(xs=st.lists(st.floats(-1e4, 1e4, allow_nan=False), min_size=1, max_size=8))
def test_wrap_pi_agrees_and_stays_in_range(xs):
    arr = ArrayOps.wrap_pi(np.array(xs))
    scal = np.array([ScalarOps.wrap_pi(float(v)) for v in xs])
    assert (arr >= -math.pi).all() and (arr <= math.pi).all()   # +pi only within rounding of the cut
    assert (scal >= -math.pi).all() and (scal < math.pi).all()
    for f in (np.cos, np.sin):                                   # the same angle as the input
        np.testing.assert_allclose(f(arr), f(scal), atol=1e-9)
        np.testing.assert_allclose(f(arr), f(np.array(xs)), atol=1e-9)


def test_the_namespace_follows_the_value():
    assert ops_of(1.0) is ScalarOps and ops_of(3) is ScalarOps and ops_of(np.zeros(3)) is ArrayOps
    assert ScalarOps.all_finite((1.0, 2.0)) and not ScalarOps.all_finite((1.0, math.inf))
    assert ArrayOps.all_finite((np.zeros(2), 0.0)) and not ArrayOps.all_finite((np.array([0.0, math.nan]),))
