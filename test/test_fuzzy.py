"""The fuzzy basis of eq. 16-17."""
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from auv_fsmc.core.fuzzy import PAPER_CENTRES, PAPER_SIGMA, FuzzyEstimator, basis


def plain(s):
    w = [math.exp(-(s - c) ** 2 / (2 * PAPER_SIGMA ** 2)) for c in PAPER_CENTRES]
    return [wi / sum(w) for wi in w]


@given(st.floats(-4.0, 4.0))
def test_equals_the_plain_normalised_gaussians_where_they_do_not_underflow(s):
    assert basis(s) == pytest.approx(plain(s), abs=1e-12)


def test_plain_normalisation_breaks_far_out_and_ours_does_not():
    with pytest.raises(ZeroDivisionError):
        plain(40.0)
    assert basis(40.0) == pytest.approx([0.0, 0.0, 0.0, 0.0, 1.0], abs=1e-100)
    assert basis(-1e300) == [1.0, 0.0, 0.0, 0.0, 0.0]


@given(st.floats(allow_nan=False, allow_infinity=True))
def test_basis_is_a_partition_of_unity_for_any_input(s):
    e = basis(s)
    assert all(0.0 <= x <= 1.0 for x in e) and sum(e) == pytest.approx(1.0)


def test_adaptation_follows_eq_18_and_projects():
    f = FuzzyEstimator(b_max=1.0)
    eps = f.basis(0.2)
    f.adapt(0.2, eps, theta=2.0, dt=0.1)
    assert f.B == pytest.approx([-2.0 * 0.2 * 0.1 * e for e in eps])
    for _ in range(10000):
        f.adapt(0.2, eps, theta=2.0, dt=0.1)
    assert min(f.B) == -1.0
