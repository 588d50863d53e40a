"""The bounded least squares of the allocation (kernels/box_lsq.py) against scipy's lsq_linear, an independent
implementation, on random problems: never a worse residual, always inside the box, the KKT conditions met."""
import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.optimize import lsq_linear

from auv_fsmc.core.kernels.box_lsq import box_lsq as _box_lsq


def box_lsq(A, b, lo, hi, x0=None):
    """The kernel on lists or arrays of any kind (it takes contiguous float arrays); x0 None: zeros."""
    A = np.ascontiguousarray(A, dtype=float)
    arr = lambda v: np.ascontiguousarray(v, dtype=float).reshape(-1)     # noqa: E731
    x, it = _box_lsq(A, arr(b), arr(lo), arr(hi), np.zeros(A.shape[1]) if x0 is None else arr(x0), 0)
    return x, int(it)


def problem(seed, n, m, rank_deficient):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, m)) * 10.0 ** rng.uniform(-2, 2, size=m)      # columns of very different scales
    if rank_deficient and m >= 2:
        A[:, -1] = A[:, 0] * rng.uniform(-2, 2)                          # two actuators that make the same wrench
    b = rng.normal(size=n) * 10.0 ** rng.uniform(-1, 3)
    lo = -10.0 ** rng.uniform(-2, 2, size=m)
    hi = np.where(rng.uniform(size=m) < 0.2, -lo * 1e-3, 10.0 ** rng.uniform(-2, 2, size=m))   # some nearly one-sided
    return A, b, lo, hi


def kkt_violation(A, b, lo, hi, x):
    """The largest multiplier of the wrong sign, over the gradient's scale."""
    g = A.T @ (A @ x - b)
    span = hi - lo
    at_lo, at_hi = x <= lo + 1e-12 * span, x >= hi - 1e-12 * span
    wrong = np.where(at_lo, np.maximum(-g, 0.0), np.where(at_hi, np.maximum(g, 0.0), np.abs(g)))
    return float(wrong.max()) / max(float(np.abs(A.T @ b).max()), 1e-300)


@given(st.integers(0, 2**32 - 1), st.integers(3, 8), st.integers(1, 6), st.booleans())
@settings(max_examples=300, deadline=None)
@example(664987168, 3, 6, False)      # more variables than equations: two exact fits apart
@example(549354650, 5, 5, False)      # scipy's BVLS out of iterations, a worse residual than ours
def test_the_residual_is_never_worse_than_scipys_and_the_box_always_holds(seed, n, m, rank_deficient):
    A, b, lo, hi = problem(seed, n, m, rank_deficient)
    x, it = box_lsq(A, b, lo, hi)
    assert np.all(x >= lo) and np.all(x <= hi)
    ref = lsq_linear(A, b, bounds=(lo, hi), method="bvls", tol=1e-14)
    r, r_ref = np.linalg.norm(A @ x - b), np.linalg.norm(A @ ref.x - b)
    assert r <= r_ref + 1e-9 * max(np.linalg.norm(b), 1.0)
    assert it < 10 * m + 10                        # ended on the optimality test, not on the iteration cap
    # Full column rank: one minimiser (with more variables than equations the minimisers are a set: 10 in 20,000
    # draws had two exact fits apart). Where scipy's BVLS converged it is that x; where it ran out of iterations
    # (status 0: 1 in 20,000 draws, its KKT violation 0.05, its residual worse) ours must meet the KKT conditions.
    if not rank_deficient and m <= n:
        if ref.status > 0:
            np.testing.assert_allclose(x, ref.x, atol=1e-6 * float(np.max(hi - lo)))
        else:
            assert kkt_violation(A, b, lo, hi, x) < 1e-9


@given(st.integers(0, 2**32 - 1), st.integers(3, 8), st.integers(1, 6))
@settings(max_examples=100, deadline=None)
def test_the_answer_meets_the_kkt_conditions_from_any_start(seed, n, m):
    A, b, lo, hi = problem(seed, n, m, False)
    x0 = np.random.default_rng(seed + 1).normal(size=m) * 100.0
    x, _ = box_lsq(A, b, lo, hi, x0=x0)
    assert kkt_violation(A, b, lo, hi, x) < 1e-9


def test_inside_a_wide_box_it_is_the_least_squares_and_at_a_tight_one_by_hand():
    """With bounds that never bind, the unconstrained solution; one variable against 2 x = 6 held to [-1, 1]: 1."""
    rng = np.random.default_rng(4)
    A, b = rng.normal(size=(6, 3)), rng.normal(size=6)
    x, _ = box_lsq(A, b, -1e6 * np.ones(3), 1e6 * np.ones(3))
    np.testing.assert_allclose(x, np.linalg.lstsq(A, b, rcond=None)[0], atol=1e-12)
    x, _ = box_lsq([[2.0]], [6.0], [-1.0], [1.0])
    assert x[0] == 1.0
    x, _ = box_lsq([[2.0], [0.0]], [-6.0, 1.0], [-1.0], [1.0])
    assert x[0] == -1.0


@pytest.mark.parametrize("x0", [None, [5.0, -5.0]])
def test_two_columns_by_hand(x0):
    """A = I, b = (3, -0.5), box [-1, 1]^2: x = (1, -0.5) (the first held, the second free)."""
    x, _ = box_lsq(np.eye(2), [3.0, -0.5], [-1.0, -1.0], [1.0, 1.0], x0=x0)
    np.testing.assert_allclose(x, [1.0, -0.5], atol=1e-15)
