"""The reference model (core/refmodel.py) against its analytic step response, its limits over
random inputs, the consistency of its outputs, and the heading's turn direction."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

from auv_fsmc.core.ops import ArrayOps
from auv_fsmc.core.refmodel import HeadingReference, ThirdOrderReference

BIG = 1e9   # limits that never bind: the linear model


def run(f, r, h, n):
    return np.array([f.step(r, h) for _ in range(n)])


def exact_step_zeta1(w, t):
    """omega^3 / (s + omega)^3, unit step: 1 - e^{-w t} (1 + w t + (w t)^2 / 2)."""
    return 1.0 - np.exp(-w * t) * (1.0 + w * t + (w * t) ** 2 / 2.0)


def test_step_response_converges_to_the_analytic_one_at_first_order():
    w, T = 1.0, 12.0
    errs = []
    for h in (0.02, 0.01, 0.005):
        n = int(round(T / h))
        out = run(ThirdOrderReference(w, 1.0, BIG, BIG), 1.0, h, n)
        t = h * np.arange(1, n + 1)
        errs.append(np.max(np.abs(out[:, 0] - exact_step_zeta1(w, t))))
    assert errs[0] < 0.02                                   # close at h = 0.02 s
    for a, b in zip(errs, errs[1:]):
        assert 0.4 < b / a < 0.6                            # halving h halves the error: first order


@pytest.mark.parametrize("zeta", [0.5, 0.8, 1.0, 1.5])
def test_the_linear_model_is_fossens_third_order_filter(zeta):
    w, h, T = 0.7, 0.001, 60.0      # long enough for the slowest pole (zeta 1.5: 0.27 rad/s) to settle
    n = int(round(T / h))
    out = run(ThirdOrderReference(w, zeta, BIG, BIG), 2.0, h, n)
    t = h * np.arange(1, n + 1)
    sys = signal.lti([w ** 3], [1.0, (2 * zeta + 1) * w, (2 * zeta + 1) * w * w, w ** 3])
    _, y, x = signal.lsim(sys, 2.0 * np.ones_like(t), t)
    assert np.max(np.abs(out[:, 0] - y)) < 5e-3
    assert abs(out[-1, 0] - 2.0) < 1e-3 and abs(out[-1, 1]) < 1e-3       # at rest on the set-point


@settings(max_examples=80, deadline=None)
@given(w=st.floats(0.1, 3.0), zeta=st.floats(0.3, 2.0), v_max=st.floats(0.01, 2.0), a_max=st.floats(0.01, 2.0),
       h=st.sampled_from([0.01, 0.05, 0.1]),
       targets=st.lists(st.floats(-100.0, 100.0), min_size=1, max_size=8), dwell=st.integers(1, 200))
def test_the_limits_are_never_exceeded_and_the_outputs_agree(w, zeta, v_max, a_max, h, targets, dwell):
    f = ThirdOrderReference(w, zeta, v_max, a_max)
    x_prev, v_prev = f.x, f.v
    for r in targets:
        for _ in range(dwell):
            x, v, a = f.step(r, h)
            assert abs(v) <= v_max * (1 + 1e-12) and abs(a) <= a_max * (1 + 1e-9)
            assert x - x_prev == pytest.approx(h * v, abs=1e-9)          # x, v, a are one trajectory
            assert v - v_prev == pytest.approx(h * a, abs=1e-12)
            x_prev, v_prev = x, v


def test_a_large_step_rises_at_the_rate_limit_and_settles():
    f = ThirdOrderReference(1.0, 1.0, 0.5, 0.2)
    out = run(f, 20.0, 0.1, 1000)
    assert np.max(out[:, 1]) == pytest.approx(0.5)                       # cruising at v_max
    assert np.max(np.abs(out[:, 2])) == pytest.approx(0.2)               # and a_max, when it binds
    assert abs(out[-1, 0] - 20.0) < 1e-3 and abs(out[-1, 1]) < 1e-6


def _reversal(eps, h=0.1, n=200):
    """A heading set-point that jumps by pi plus a tiny cross-track term eps (either sign)."""
    f = HeadingReference(1.0, 1.0, 0.3, 0.2)
    for _ in range(50):
        f.step(0.0, h)
    return run(f, math.pi + eps, h, n)     # wrapped: pi + eps is -pi + eps for eps > 0


@pytest.mark.parametrize("eps", [-1e-6, 1e-6, -0.05, 0.05, 0.0])
def test_a_reversal_always_turns_the_same_way(eps):
    out = _reversal(eps)
    assert np.all(np.diff(out[:, 0]) >= -1e-12)            # starboard, never back
    assert out[-1, 0] == pytest.approx(math.pi + eps, abs=1e-3)
    assert np.max(np.abs(out[:, 1])) <= 0.3 + 1e-12 and np.max(np.abs(out[:, 2])) <= 0.2 + 1e-9


def test_a_small_heading_change_takes_the_short_way_across_pi():
    f = HeadingReference(1.0, 1.0, 0.3, 0.2, psi0=3.0)
    out = run(f, -3.0, 0.1, 300)                             # -3 rad is 0.28 rad to starboard of 3 rad
    assert out[-1, 0] == pytest.approx(2 * math.pi - 3.0, abs=1e-3)       # unwrapped: no jump of 2 pi
    assert np.max(np.abs(np.diff(out[:, 0]))) <= 0.03 + 1e-12


def test_a_batch_filters_each_vehicle_as_alone():
    psi0 = np.array([0.0, 1.0, -2.0, 3.0])
    targets = np.array([math.pi, -1.0, 2.5, -3.0])
    fb = HeadingReference(0.8, 1.2, 0.25, 0.15, psi0=psi0, xp=ArrayOps)
    outb = np.array([fb.step(targets, 0.1) for _ in range(150)])
    for j in range(4):
        fs = HeadingReference(0.8, 1.2, 0.25, 0.15, psi0=float(psi0[j]))
        outs = np.array([fs.step(float(targets[j]), 0.1) for _ in range(150)])
        np.testing.assert_allclose(outb[:, :, j], outs, rtol=0, atol=1e-12)


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="omega, zeta, v_max, a_max > 0"):
        ThirdOrderReference(0.0, 1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="hysteresis"):
        HeadingReference(1.0, 1.0, 0.3, 0.2, hysteresis=4.0)


@pytest.mark.parametrize("zeta", [0.7, 1.0, 1.5])
def test_a_ramp_lags_by_the_analytic_amount_and_not_at_all_with_its_rate_fed_forward(zeta):
    """A ramp r = c t: the plain filter (type 1 in velocity) settles at the lag
    x - r = -(2 zeta + 1) c / omega (the ratio of the two lowest coefficients of its
    denominator); with r' = c fed forward the lag is zero. (Both less the one step c h by which
    the discrete x+ = x + h v+ leads.)"""
    w, c, h, T = 0.8, 0.3, 0.01, 80.0
    n = int(round(T / h))
    plain, fed = ThirdOrderReference(w, zeta, BIG, BIG), ThirdOrderReference(w, zeta, BIG, BIG)
    for k in range(n):
        r = c * (k + 1) * h
        x_plain = plain.step(r, h)[0]
        x_fed, v_fed, _ = fed.step(r, h, c)
    assert x_plain - r == pytest.approx(-(2 * zeta + 1) * c / w + c * h, abs=1e-6)
    assert x_fed - r == pytest.approx(c * h, abs=1e-6) and v_fed == pytest.approx(c, abs=1e-9)


def test_the_reference_model_starts_on_the_vehicle_and_keeps_its_limits_over_long_gaps():
    from auv_fsmc.core.refmodel import ReferenceModel, ReferenceModelConfig
    from helpers import nav
    cfg = ReferenceModelConfig()
    m = ReferenceModel(cfg, nav(z=3.0, psi=1.0, u=0.5, w=0.1, r=0.05))
    out = m.step(1.0, 3.0, 0.5, 0.0)                      # no time yet: exactly the vehicle's state
    assert out == (1.0, 0.05, 0.0, 3.0, 0.1, 0.0, 0.5, 0.0)
    out = m.step(-2.0, 10.0, 2.0, 5.0)                    # 5 s in sub-steps of at most 0.25 / omega
    assert abs(out[1]) <= cfg.heading.rate_max and abs(out[4]) <= cfg.depth.rate_max
    assert abs(out[7]) <= cfg.speed.rate_max + 1e-12
    out = m.step(-2.0, 10.0, 2.0, 1e6)                    # a paused source: restarted on the set-points
    assert out[0] == pytest.approx(-2.0) and out[3] == 10.0 and out[6] == 2.0 and out[4] == 0.0


def test_the_start_clips_each_rate_with_its_own_limit():
    """A vehicle turning at 0.5 rad/s and diving at 0.3 m/s: the heading filter starts at its own
    limit 0.2 rad/s, the depth filter at the vehicle's 0.3 m/s (within its 0.5 m/s); by hand."""
    from auv_fsmc.core.refmodel import ReferenceModel, ReferenceModelConfig
    from helpers import nav
    cfg = ReferenceModelConfig()
    m = ReferenceModel(cfg, nav(z=3.0, psi=1.0, u=1.0, w=0.3, r=0.5))
    assert m.heading.v == pytest.approx(cfg.heading.rate_max) == 0.2
    assert m.depth.v == pytest.approx(0.3)
    m = ReferenceModel(cfg, nav(z=3.0, psi=1.0, u=1.0, w=0.8, r=0.1))
    assert m.heading.v == pytest.approx(0.1) and m.depth.v == pytest.approx(cfg.depth.rate_max) == 0.5
