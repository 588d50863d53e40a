"""Tests that would catch plausible one-line bugs in the core (no rclpy needed): the plant's RK4
stage times, IAE's dt, the Gauss-Markov current's stationary deviation."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auv_fsmc.core.disturbances import Current, SinusoidDisturbance
from auv_fsmc.core.metrics import dof_metrics
from auv_fsmc.core.models import make_model
from auv_fsmc.core.paths import config_dir
from auv_fsmc.core.plant import Plant
from auv_fsmc.core.vehicle import load_vehicle

TAU = (100.0, 60.0, 100.0, 0.0, 0.0, 3.0)


def _plant(dt, model="paper"):
    m = make_model(model, load_vehicle(config_dir() / "vehicles" / "paper.yaml"))
    # fast against dt, so the stage times matter; velocities that never cross zero, where the
    # quadratic drag |v| v is not smooth enough for RK4's full order
    dist = SinusoidDisturbance((20.0, 0.0, 30.0, 0.0, 0.0, 1.0), 2.0, 0.3)
    x0 = m.initial_state((0.0, 0.0, 1.0, 0.0, 0.0, 0.2), (1.0, 0.2, 0.5, 0.0, 0.0, 0.3))
    return m, dist, Plant(m, dt, x0, dist, tau_max=(1e4,) * 6)


def _reference(m, dist, x0, t_end):
    sol = solve_ivp(lambda t, x: m.deriv(t, tuple(x), TAU, dist(t)), (0.0, t_end), np.array(x0),
                    method="DOP853", rtol=1e-12, atol=1e-12)
    return sol.y[:, -1]


def _error(dt, model):
    m, dist, p = _plant(dt, model)
    x0 = p.x
    for _ in range(int(round(2.0 / dt))):
        p.step(TAU)
    return np.max(np.abs(np.array(p.x) - _reference(m, dist, x0, 2.0)))


def test_plant_step_against_solve_ivp_with_a_time_varying_disturbance():
    """Plant.step itself (not rk4_step on a frozen disturbance) against an independent integrator,
    and its order: halving dt divides the error by about 2^4. A disturbance sampled at the wrong
    stage time drops the order to 1."""
    errs = [_error(dt, "paper") for dt in (0.1, 0.05, 0.025)]
    assert errs[-1] < 1e-6
    orders = [math.log2(a / b) for a, b in zip(errs, errs[1:])]
    assert all(3.5 < o < 4.5 for o in orders), (errs, orders)


def test_six_dof_plant_step_against_solve_ivp():
    assert _error(0.025, "fossen6dof") < 2e-5


def test_plant_substeps_agree_with_solve_ivp():
    """A step past RK4's stability bound is split; the split step is still accurate."""
    m, dist, p = _plant(1.0)
    p.x = p.x[:4] + (40.0,) + p.x[5:]          # 40 m/s: 2 d |u| dt / m = 97 >> 2.8
    x0 = p.x
    p.step(TAU)
    assert p.substeps > 0
    ref = _reference(m, dist, x0, 1.0)
    np.testing.assert_allclose(p.x, ref, atol=2e-3)
    one = Plant(m, 1.0, x0, dist, tau_max=(1e4,) * 6)
    one._substeps = lambda tau, d: (1, None)   # what a single RK4 step of 1 s would give
    try:
        one.step(TAU)
        assert np.max(np.abs(np.array(one.x) - ref)) > 1.0
    except ArithmeticError:
        pass


def test_iae_is_the_integral_over_time():
    """Hand computation: e = 1, -2, 3 held for dt = 0.5 s each (the last sample holds the last
    interval): IAE = 0.5 (1 + 2 + 3) = 3; RMS = sqrt(14 / 3); int tau^2 dt = 0.5 (1 + 4 + 9) = 7."""
    m = dof_metrics([0.0, 0.5, 1.0], [1.0, -2.0, 3.0], [1.0, 2.0, -3.0], [0, 0, 1], t_transient=0.6)
    assert m["iae"] == pytest.approx(3.0)
    assert m["rms"] == pytest.approx(math.sqrt(14.0 / 3.0))
    assert m["effort_int_tau2"] == pytest.approx(7.0)
    assert m["total_variation"] == pytest.approx(1.0 + 5.0)
    assert m["time_saturated"] == pytest.approx(0.5)
    assert m["rms_after_transient"] == pytest.approx(3.0)


def test_gauss_markov_current_has_its_stationary_deviation():
    """sigma is the stationary standard deviation for any mu dt (the exact discretisation
    sqrt(1 - a^2); sqrt(1 - a) would give sigma / sqrt(1 + a), 30 % low here), and the lag-one
    correlation is a = exp(-mu dt)."""
    c = Current((0.2, -0.1, 0.0), mu=0.5, sigma=0.3, rng=np.random.default_rng(7))
    dt, n = 0.1, 60_000
    v = np.empty((n, 2))
    for k in range(n):
        c.advance(dt)
        v[k] = c.velocity[:2]
    v = v[2000:] - np.array([0.2, -0.1])
    assert np.std(v, axis=0) == pytest.approx([0.3, 0.3], rel=0.06)
    a = math.exp(-0.5 * dt)
    assert np.corrcoef(v[:-1, 0], v[1:, 0])[0, 1] == pytest.approx(a, abs=0.01)


def test_a_plain_pip_install_finds_its_config_in_the_environments_share(tmp_path, monkeypatch):
    """`pip install .` (not editable) puts config/ under <prefix>/share/auv_fsmc (setup.py's
    data_files), not beside the package: the nodes must look there (they did not: 'vehicle file
    .../site-packages/config/vehicles/paper.yaml: cannot be read')."""
    from auv_fsmc.core import paths
    share = tmp_path / "share" / "auv_fsmc" / "config"
    share.mkdir(parents=True)
    monkeypatch.setattr(paths.sys, "prefix", str(tmp_path))
    monkeypatch.setattr(paths, "_SOURCE_CONFIG", tmp_path / "site-packages" / "config")
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    assert paths.config_dir() == share
    assert paths.resolve_config("vehicles/paper.yaml") == share / "vehicles" / "paper.yaml"
