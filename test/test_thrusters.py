"""Thrusters (core/thrusters.py): the configuration matrix, allocation (exact where it can be,
the best bounded wrench where it cannot, against an independent solver), first-order dynamics,
and the paper vehicle flying its route through allocated thrusters."""
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import lsq_linear

from auv_fsmc.core.errors import ConfigError
from auv_fsmc.core.failures import failure_reasons
from auv_fsmc.core.paths import config_dir
from auv_fsmc.core.scenario import Scenario
from auv_fsmc.core.simulator import simulate
from auv_fsmc.core.thrusters import Allocator, Thruster, ThrusterBank, configuration_matrix, parse_thrusters
from auv_fsmc.core.vehicle import load_vehicle, parse_vehicle


def vectored(limit=1e4, weights=None):
    """A redundant layout of 8 thrusters (four horizontal at 45°, four vertical, as BlueROV2
    Heavy's): B has full rank 6."""
    s = math.sqrt(0.5)
    spec = [((0.2, 0.1, 0.0), (s, -s, 0.0)), ((0.2, -0.1, 0.0), (s, s, 0.0)),
            ((-0.2, 0.1, 0.0), (s, s, 0.0)), ((-0.2, -0.1, 0.0), (s, -s, 0.0)),
            ((0.12, 0.22, 0.0), (0.0, 0.0, 1.0)), ((0.12, -0.22, 0.0), (0.0, 0.0, 1.0)),
            ((-0.12, 0.22, 0.0), (0.0, 0.0, 1.0)), ((-0.12, -0.22, 0.0), (0.0, 0.0, 1.0))]
    w = weights or [1.0] * 8
    return [Thruster(f"t{i}", r, d, -limit, limit, 1e4, 0.0, w[i]) for i, (r, d) in enumerate(spec)]


def test_the_configuration_matrix_by_hand():
    """A stern thruster 0.35 m to port pushing forward makes X = f and N = +0.35 f (FRD: y starboard,
    so port is y < 0 and N = x d_y - y d_x); a vertical one 0.5 m ahead pushing down makes Z = f and
    M = -0.5 f (bow down is negative pitch)."""
    B = configuration_matrix([Thruster("p", (-0.8, -0.35, 0.0), (1.0, 0.0, 0.0), -1, 1, 1, 0),
                              Thruster("v", (0.5, 0.0, 0.0), (0.0, 0.0, 1.0), -1, 1, 1, 0)])
    np.testing.assert_allclose(B[:, 0], [1, 0, 0, 0, 0, 0.35], atol=1e-15)
    np.testing.assert_allclose(B[:, 1], [0, 0, 1, 0, -0.5, 0], atol=1e-15)


def test_every_unit_wrench_of_a_redundant_layout_is_made_exactly():
    a = Allocator(vectored())
    assert np.linalg.matrix_rank(a.B) == 6
    for i in range(6):
        e = np.eye(6)[i] * 10.0
        f, made = a.allocate(e)
        np.testing.assert_allclose(made, e, atol=1e-9)
        np.testing.assert_allclose(a.B @ f, e, atol=1e-9)
    assert a.saturated == 0


@given(st.lists(st.floats(-50, 50), min_size=6, max_size=6), st.lists(st.floats(-1, 1), min_size=2, max_size=2),
       st.lists(st.floats(0.2, 5.0), min_size=8, max_size=8))
@settings(max_examples=60, deadline=None)
def test_the_weighted_pseudo_inverse_is_the_least_thrust_that_makes_the_wrench(tau, c, w):
    """Any other exact solution (plus a null-space vector of B) has a larger W-norm."""
    a = Allocator(vectored(weights=w))
    f, made = a.allocate(tau)
    np.testing.assert_allclose(made, tau, atol=1e-8)
    null = np.linalg.svd(a.B)[2][6:]             # the 2 null-space directions of B (8 - 6)
    W = np.diag(w)
    other = f + c @ null
    np.testing.assert_allclose(a.B @ other, tau, atol=1e-8)
    assert other @ W @ other >= f @ W @ f - 1e-9


@given(st.lists(st.floats(-800, 800), min_size=6, max_size=6))
@settings(max_examples=60, deadline=None)
def test_with_saturation_the_achieved_wrench_is_the_best_bounded_one(tau):
    """Against scipy's trust-region solver on the bounded problem without the tie-break term: the
    same residual |B f - tau| (to 1e-6 of the wrench), and every thrust within its bounds."""
    lay = vectored(limit=40.0)
    a = Allocator(lay)
    f, made = a.allocate(tau)
    assert np.all(f >= -40.0 - 1e-12) and np.all(f <= 40.0 + 1e-12)
    ref = lsq_linear(a.B, np.array(tau), bounds=(-40.0, 40.0), method="trf", tol=1e-12)
    r_ours, r_ref = np.linalg.norm(made - tau), np.linalg.norm(a.B @ ref.x - tau)
    assert r_ours <= r_ref + 1e-6 * max(1.0, np.linalg.norm(tau))


def test_the_wrench_weight_says_what_is_given_up_last():
    """400 N of surge and 100 N m of yaw asked of two stern thrusters of 150 N at +-0.35 m. With
    the port one at +150 N and the starboard one at t, X = 150 + t and N = 0.35 (150 - t); the
    weighted error (X - 400)^2 + w_N (N - 100)^2 is least at t = (250 - 16.625 w_N) / (1 + 0.1225 w_N)
    (by hand). Equal weights: t = 208 -> 150, X = 300 N, N = 0; w_N = 100: t = -106.6 N,
    X = 43.4 N, N = 89.8 N m."""
    v = load_vehicle(config_dir() / "vehicles" / "paper.yaml")
    tau = [400.0, 0.0, 0.0, 0.0, 0.0, 100.0]
    _, even = Allocator(v.thrusters).allocate(tau)
    assert even[0] == pytest.approx(300.0, abs=1e-3) and abs(even[5]) < 1e-3
    w_n = 100.0
    _, yaw_first = Allocator(v.thrusters, (1.0, 1.0, 1.0, 1.0, 1.0, w_n)).allocate(tau)
    t = (250.0 - 16.625 * w_n) / (1.0 + 0.1225 * w_n)
    assert yaw_first[0] == pytest.approx(150.0 + t, abs=1e-3)
    assert yaw_first[5] == pytest.approx(0.35 * (150.0 - t), abs=1e-3)


def test_the_allocator_node_parameters_reach_the_allocation():
    """thruster_allocator.wrench_weight from a params override is the weighting the allocation uses."""
    from auv_fsmc.core.scenario import make_allocator
    sc = Scenario.from_params_file(None, {"thruster_allocator": {"wrench_weight": [1.0, 1.0, 1.0, 1.0, 1.0, 100.0]}})
    _, made = make_allocator(sc.allocator).allocate([400.0, 0.0, 0.0, 0.0, 0.0, 100.0])
    _, ref = Allocator(load_vehicle(config_dir() / "vehicles" / "paper.yaml").thrusters,
                       (1.0, 1.0, 1.0, 1.0, 1.0, 100.0)).allocate([400.0, 0.0, 0.0, 0.0, 0.0, 100.0])
    np.testing.assert_allclose(made, ref)
    assert made[5] > 80.0          # yaw kept (equal weights would give it up: 0 N m)


def test_what_no_thruster_can_make_is_left_out_and_said():
    """The paper vehicle's layout has no sway or roll thruster: those components are not made,
    and the achieved wrench says so; the rest is made exactly."""
    v = load_vehicle(config_dir() / "vehicles" / "paper.yaml")
    a = Allocator(v.thrusters)
    f, made = a.allocate([100.0, 40.0, 50.0, 10.0, -20.0, 20.0])
    np.testing.assert_allclose(made, [100.0, 0.0, 50.0, 0.0, -20.0, 20.0], atol=1e-9)


def test_a_thruster_follows_its_command_with_its_time_constant_and_rate_limit():
    bank = ThrusterBank([Thruster("a", (0, 0, 0), (1.0, 0.0, 0.0), -100.0, 100.0, 1e6, 0.5)])
    dt, fc = 0.1, 80.0
    means = []
    for k in range(1, 21):
        means.append(bank.step([fc], dt)[0])
        assert bank.f[0] == pytest.approx(fc * (1.0 - math.exp(-k * dt / 0.5)), rel=1e-12)
    # the mean over the first step: fc (1 - (T/dt)(1 - e^{-dt/T}))
    assert means[0] == pytest.approx(fc * (1.0 - 0.5 / dt * (1.0 - math.exp(-dt / 0.5))), rel=1e-12)
    bank = ThrusterBank([Thruster("a", (0, 0, 0), (1.0, 0.0, 0.0), -100.0, 100.0, 200.0, 0.0)])
    bank.step([500.0], 0.1)                    # clipped to 100 N, reached at 200 N/s: 20 N per step
    assert bank.f[0] == pytest.approx(20.0)
    for _ in range(10):
        bank.step([500.0], 0.1)
    assert bank.f[0] == pytest.approx(100.0)


@pytest.mark.parametrize("mode", ["fsmc", "smc_tanh"])
def test_the_paper_vehicle_flies_its_route_through_allocated_thrusters(mode):
    """actuation: thrusters (the vehicle file's four thrusters, a 0.1 s lag): every waypoint inside
    its sphere and no failure reason; the allocation makes every commanded X, Z, N (no thruster at
    its limit on this route), and tracking stays within 10 % of the ideal-wrench run's."""
    base = {"fsmc_controller": {"mode": mode}}
    ideal = simulate(Scenario.from_params_file(config_dir() / "paper_disturbed.yaml", base)).metrics()
    r = simulate(Scenario.from_params_file(config_dir() / "paper_disturbed.yaml",
                                           {**base, "plant_sim": {"actuation": "thrusters"}}))
    m = r.metrics()
    assert failure_reasons(m) == [] and len(m["waypoint_arrivals"]) == 5
    np.testing.assert_allclose(r.tau_achieved[:, [0, 2, 5]], r.tau[:, [0, 2, 5]], atol=1e-9)
    for d in ("surge", "heave", "yaw"):
        assert m[d]["rms_steady"] <= 1.1 * ideal[d]["rms_steady"] + 1e-4, d


def test_the_wrench_actuation_is_unchanged_and_thrusters_need_a_thrusters_section(tmp_path):
    sc = Scenario.from_params_file(config_dir() / "paper_disturbed.yaml")
    assert sc.plant["actuation"] == "wrench" and simulate(sc).thrust_cmd is None
    with pytest.raises(ConfigError, match="no thrusters section"):
        Scenario.from_params_file(config_dir() / "paper.yaml", {"plant_sim": {
            "actuation": "thrusters", "vehicle_file": str(Path(__file__).parent / "vehicles" / "semi_only.yaml")}}
        ).build()


@pytest.mark.parametrize("bad,needle", [
    ({"direction": [1.0, 1.0, 0.0]}, "unit vector"),
    ({"f_min": 10.0, "f_max": 5.0}, "below f_max"),
    ({"time_constant": float("nan")}, "time_constant"),
    ({"rate_max": 0.0}, "positive"),
    ({"positon": [0, 0, 0]}, "unknown key"),
    ({"position": [0.0, 0.0]}, "3 finite numbers"),
    ({"name": ""}, "name"),
])
def test_a_bad_thruster_entry_names_itself(bad, needle):
    t = {"name": "a", "position": [0.0, 0.0, 0.0], "direction": [1.0, 0.0, 0.0], "f_min": -1.0, "f_max": 1.0,
         "rate_max": 10.0, "time_constant": 0.1}
    with pytest.raises(ConfigError, match=needle):
        parse_thrusters([{**t, **bad}])
    with pytest.raises(ConfigError, match="unique"):
        parse_thrusters([t, t])
    with pytest.raises(ConfigError, match="non-empty list"):
        parse_vehicle({"semi_decoupled": {k: 1.0 for k in ("m_u", "m_v", "m_w", "m_r", "c_u", "c_v", "c_r", "d_u",
                                                           "d_v", "d_w", "d_r")}, "thrusters": []})


def test_a_dead_band_gives_no_thrust_and_propeller_speeds_make_the_thrust():
    t = Thruster("a", (0, 0, 0), (1.0, 0.0, 0.0), -100.0, 100.0, 1e6, 0.0, dead_band=2.0, k_n=0.01)
    bank = ThrusterBank([t])
    bank.step([1.9], 0.1)
    assert bank.f[0] == 0.0
    bank.step([-2.5], 0.1)
    assert bank.f[0] == -2.5
    for f in (-80.0, -2.5, 0.0, 3.0, 64.0):
        n = t.propeller_speed(f)
        assert t.k_n * n * abs(n) == pytest.approx(f) and (n >= 0) == (f >= 0)
    assert Thruster("b", (0, 0, 0), (1.0, 0.0, 0.0), -1, 1, 1, 0).dead_band == 0.0
    with pytest.raises(ConfigError, match="k_n"):
        parse_thrusters([{"name": "a", "position": [0, 0, 0], "direction": [1, 0, 0], "f_min": -1.0, "f_max": 1.0,
                          "rate_max": 1.0, "time_constant": 0.1, "k_n": -1.0}])


def test_a_saturated_allocation_imports_nothing_and_needs_no_scipy():
    """scipy.optimize takes about a second to import (seconds under load): imported inside the first
    saturated allocation it stalled a real-time thruster_allocator (odom -> thrust reply 0.53 s idle,
    0.76 s beside two CPU hogs, against 15 ms). The bounded solver is the project's own now
    (kernels/box_lsq.py): a fresh interpreter makes the REMUS's allocator and saturates it without
    scipy.optimize being imported and without any new module in the first saturated call."""
    import subprocess
    import sys
    code = ("import sys\n"
            "from auv_fsmc.core.scenario import make_allocator\n"
            "from auv_fsmc.core.params import ALLOCATOR, validate\n"
            "a = make_allocator(validate(ALLOCATOR, {'vehicle_file': 'vehicles/remus100.yaml', "
            "'actuation': 'thrusters_and_fins'}, 'thruster_allocator'))\n"
            "before = set(sys.modules)\n"
            "f, made = a.allocate([100.0, 0.0, 0.0, 0.0, 50.0, 50.0], 1.5)\n"
            "assert a.saturated == 1, a.saturated\n"
            "assert set(sys.modules) == before, set(sys.modules) - before\n"
            "assert 'scipy.optimize' not in sys.modules\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]


@pytest.mark.parametrize("scale", [1e154, 1e300])
def test_an_absurd_wrench_is_allocated_in_its_direction(scale):
    """1e300 N of surge gave -250 N on a vertical thruster that cannot act on surge: least squares in
    1e300 lose every digit. It is allocated as a wrench of its direction: what 1e6 N gives (all
    saturation), with nothing made in the components not asked for."""
    v = load_vehicle(config_dir() / "vehicles/paper.yaml")
    a = Allocator(v.thrusters)
    for axis in (0, 2, 5):
        tau = np.zeros(6)
        tau[axis] = scale
        f, made = a.allocate(tau)
        tau[axis] = 1e6
        f_ref, made_ref = a.allocate(tau)
        np.testing.assert_allclose(f, f_ref, atol=1e-6 * float(np.abs(a.hi).max()))
        others = [i for i in range(6) if i != axis]
        assert np.all(np.abs(made[others]) <= 1e-6 * np.abs(made[axis]) + 1e-9)
        assert np.all(f >= a.lo - 1e-9) and np.all(f <= a.hi + 1e-9)
