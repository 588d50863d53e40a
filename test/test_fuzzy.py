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
    f = FuzzyEstimator()
    eps = f.basis(0.2)
    f.adapt(0.2, eps, theta=2.0, dt=0.1, d_max=1.0)            # no leakage: eq. 18 exactly
    assert f.B == pytest.approx([-2.0 * 0.2 * 0.1 * e for e in eps])
    for _ in range(10000):
        f.adapt(0.2, eps, theta=2.0, dt=0.1, d_max=1.0)
    assert min(f.B) == -1.0


def test_the_leakage_is_the_e_modification_by_hand():
    """B_r' = -theta (s eps_r + sigma_e |s| B_r / d_max), one Euler step from given weights."""
    f = FuzzyEstimator(B0=[1.0, -2.0, 3.0, 0.5, 0.0])
    s, theta, dt, d_max, sig = -0.3, 5.0, 0.1, 10.0, 0.2
    eps = f.basis(s)
    B0 = list(f.B)
    f.adapt(s, eps, theta, dt, d_max, sig)
    assert f.B == pytest.approx([b - theta * dt * (s * e + sig * abs(s) * b / d_max) for b, e in zip(B0, eps)])
    f2 = FuzzyEstimator(B0=B0)
    f2.adapt(0.0, f2.basis(0.0), theta, dt, d_max, sig)      # s = 0: no learning and no leakage
    assert f2.B == B0
