"""SMC/FSMC (eq. 9-18): steady states under a constant unknown disturbance, saturation, adaptation."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_fsmc.core.control import SlidingModeController
from auv_fsmc.core.disturbances import ConstantDisturbance
from auv_fsmc.core.guidance import Reference
from auv_fsmc.core.models import PaperModel
from auv_fsmc.core.paths import config_dir
from auv_fsmc.core.plant import Plant
from auv_fsmc.core.scenario import Scenario, controller_config

SC = Scenario.defaults()


def hold(mode, d6, T=300.0, z_d=2.0, psi_d=0.5, u_d=0.0, **over):
    """Exact model, constant disturbance force d6 on the vehicle; hold depth, heading and speed."""
    p = dict(SC.controller, mode=mode, **over)
    ctrl = SlidingModeController(controller_config(p))
    plant = Plant(PaperModel(ctrl_vehicle()), 0.1, disturbance=ConstantDisturbance(tuple(d6)))
    for _ in range(int(T / 0.1)):
        nav = plant.measure()
        ref = Reference(nav.t, psi_d, 0.0, z_d, 0.0, u_d)
        out = ctrl.step(nav, ref)
        plant.step(out.tau)
    return plant.true_nav(), out


def ctrl_vehicle():
    from auv_fsmc.core.paths import resolve_config
    from auv_fsmc.core.vehicle import load_vehicle
    return load_vehicle(resolve_config(SC.controller["vehicle_file"]))


D = (8.0, 0.0, 12.0, 0.0, 0.0, 3.0)


def test_smc_tanh_keeps_the_boundary_layer_offset():
    """m s' = d - k tanh(s/phi) settles at s = phi atanh(d/k); with x~' = 0, x~ = s / lam."""
    g = SC.controller
    nav, out = hold("smc_tanh", D)
    z_err = g["heave.phi"] * math.atanh(D[2] / g["heave.k"]) / g["heave.lam"]
    psi_err = g["yaw.phi"] * math.atanh(D[5] / g["yaw.k"]) / g["yaw.lam"]
    u_err = g["surge.phi"] * math.atanh(D[0] / g["surge.k"])
    assert nav.z - 2.0 == pytest.approx(z_err, rel=1e-3)
    assert nav.psi - 0.5 == pytest.approx(psi_err, rel=1e-3)
    assert nav.u - 0.0 == pytest.approx(u_err, rel=1e-3)


def test_fsmc_learns_the_disturbance_and_removes_the_offset():
    nav, out = hold("fsmc", D, T=400.0)
    assert abs(nav.z - 2.0) < 1e-3 and abs(nav.psi - 0.5) < 1e-3 and abs(nav.u) < 1e-3
    # d_hat -> -d: the estimate is the force the law adds to cancel the disturbance (eq. 13)
    assert out.dofs["heave"].d_hat == pytest.approx(-D[2], rel=1e-2)
    assert out.dofs["yaw"].d_hat == pytest.approx(-D[5], rel=1e-2)
    assert out.dofs["surge"].d_hat == pytest.approx(-D[0], rel=1e-2)


def test_from_large_errors_the_estimate_stays_within_its_bound_and_the_disturbance_is_rejected_exactly():
    """A 5 m depth error and a 3.1 rad heading error at t = 0 under a constant force: |d_hat| never
    leaves d_max (the projection), the reaching transient is not latched into the weights (d_hat
    ends at -d, the force the law adds to cancel it), and the e-modification's leakage vanishes
    with s, so the steady error goes to 0 (<= 1e-6), as the equilibrium analysis of
    docs/control.md says; the smc_tanh law keeps its boundary-layer offset."""
    g = SC.controller
    p = dict(g, mode="fsmc")
    ctrl = SlidingModeController(controller_config(p))
    plant = Plant(PaperModel(ctrl_vehicle()), 0.1, disturbance=ConstantDisturbance(D))
    for _ in range(4000):
        nav = plant.measure()
        out = ctrl.step(nav, Reference(nav.t, 3.1, 0.0, 5.0, 0.0, 0.0))
        for dof in ("surge", "heave", "yaw"):
            assert abs(out.dofs[dof].d_hat) <= g[f"{dof}.d_max"] + 1e-12
        plant.step(out.tau)
    assert abs(nav.z - 5.0) < 1e-6 and abs(nav.psi - 3.1) < 1e-6 and abs(nav.u) < 1e-6
    for dof, d in (("surge", D[0]), ("heave", D[2]), ("yaw", D[5])):
        assert out.dofs[dof].d_hat == pytest.approx(-d, rel=1e-4)


def test_fsmc_tracks_at_least_ten_times_better_than_smc_tanh_under_a_constant_force():
    n_t, _ = hold("smc_tanh", D)
    n_f, _ = hold("fsmc", D, T=400.0)
    assert abs(n_f.z - 2.0) * 10 < abs(n_t.z - 2.0)


def test_commands_saturate_and_adaptation_freezes_while_saturated():
    over = {"heave.tau_max": 5.0}
    p = dict(SC.controller, mode="fsmc", **over)
    ctrl = SlidingModeController(controller_config(p))
    plant = Plant(PaperModel(ctrl_vehicle()), 0.1, disturbance=ConstantDisturbance((0, 0, 50.0, 0, 0, 0)))
    prev, frozen = None, 0
    for _ in range(3000):
        nav = plant.measure()
        out = ctrl.step(nav, Reference(nav.t, 0.0, 0.0, 2.0, 0.0, 0.0))
        assert abs(out.tau[2]) <= 5.0
        if prev is not None and prev.dofs["heave"].saturated:
            assert out.dofs["heave"].B == prev.dofs["heave"].B
            frozen += 1
        prev = out
        plant.step(out.tau)
    assert out.dofs["heave"].saturated and frozen > 2500


def test_weights_stay_bounded_under_a_large_disturbance_for_a_long_time():
    """Projection keeps every |B_r| <= d_max even when the disturbance exceeds what can be learned."""
    p = dict(SC.controller, mode="fsmc", **{"heave.d_max": 20.0, "heave.tau_max": 1e4})
    ctrl = SlidingModeController(controller_config(p))
    plant = Plant(PaperModel(ctrl_vehicle()), 0.1, disturbance=ConstantDisturbance((0, 0, 200.0, 0, 0, 0)))
    for _ in range(5000):
        nav = plant.measure()
        out = ctrl.step(nav, Reference(nav.t, 0.0, 0.0, 2.0, 0.0, 0.0))
        plant.step(out.tau)
        assert max(abs(b) for b in out.dofs["heave"].B) <= 20.0
    assert max(abs(b) for b in out.dofs["heave"].B) == pytest.approx(20.0)


def test_sign_mode_uses_the_sign_function():
    p = dict(SC.controller, mode="smc_sign")
    ctrl = SlidingModeController(controller_config(p))
    from helpers import nav
    out = ctrl.step(nav(z=1.0), Reference(0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    # z~ = 1, s = lam > 0, tau_z = m_hat (0 - lam * 0) - k sgn(s)
    assert out.tau[2] == pytest.approx(-SC.controller["heave.k"])


# -- eq. 3: the eta-frame laws mapped to the body wrench -----------------------------------

def test_level_flight_maps_the_laws_to_the_wrench_bit_for_bit():
    """The paper model reports phi = theta = 0 exactly: the wrench is the laws' outputs, as
    before eq. 3 was applied, over the whole paper mission."""
    from auv_fsmc.core.scenario import Scenario
    sc = Scenario.from_params_file(config_dir() / "paper_disturbed.yaml")
    plant, g, c = sc.build()
    for _ in range(1500):
        n = plant.measure()
        out = c.step(n, g.update(n))
        d = out.dofs
        assert out.tau == (d["surge"].tau, 0.0, d["heave"].tau, 0.0, 0.0, d["yaw"].tau)
        plant.step(out.tau)


@settings(max_examples=200, deadline=None)
@given(phi=st.floats(-1.2, 1.2), theta=st.floats(-1.2, 1.2), psi=st.floats(-3.1, 3.1),
       X=st.floats(-300, 300), Fz=st.floats(-500, 500), M=st.floats(-100, 100))
def test_the_body_wrench_makes_exactly_the_eta_frame_force_and_moment(phi, theta, psi, X, Fz, M):
    """tau_eta = J^-T tau (eq. 3), checked with scipy's rotation and the Euler-rate matrix: the
    body force less the surge force is F_z along NED z and nothing else; the body moment is the
    generalised moment M on psi and nothing on phi or theta."""
    from scipy.spatial.transform import Rotation

    from auv_fsmc.core.kinematics import body_wrench_from_eta, euler_rate_matrix
    from auv_fsmc.core.ops import ScalarOps
    tau = np.array(body_wrench_from_eta(ScalarOps, phi, theta, X, Fz, M))
    R = Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix()        # body FRD -> NED
    np.testing.assert_allclose(R @ (tau[:3] - [X, 0.0, 0.0]), [0.0, 0.0, Fz], atol=1e-9)
    T = euler_rate_matrix(phi, theta)
    np.testing.assert_allclose(np.linalg.solve(T.T, tau[3:]), [0.0, 0.0, M], atol=1e-9)


@pytest.mark.parametrize("case", [
    {"plant_sim": {"current_ned": [0.0, 0.3, 0.0]}},
    {"plant_sim": {"current_ned": [-0.3, 0.0, 0.0]}},
    {"fsmc_controller": {"estimate_scale.inertia": 0.5, "estimate_scale.damping": 0.5, "estimate_scale.coriolis": 0.5}},
    {"fsmc_controller": {"estimate_scale.inertia": 1.5, "estimate_scale.damping": 1.5, "estimate_scale.coriolis": 1.5}},
    {"plant_sim": {"model": "fossen6dof", "current_ned": [0.0, 0.3, 0.0]}},
], ids=["cross-current", "head-current", "mismatch-0.5", "mismatch-1.5", "6dof-cross-current"])
def test_fsmc_flies_the_disturbed_route_in_a_current_and_with_a_50_percent_mismatch(case):
    """Every waypoint inside its sphere, in order, no circling, no saturation, the estimate within
    its bound, |pitch| <= 0.35 rad (docs/control.md, "Beyond the paper's case")."""
    from auv_fsmc.core.simulator import simulate
    over = {k: dict(v) for k, v in case.items()}
    over.setdefault("fsmc_controller", {})["mode"] = "fsmc"
    sc = Scenario.from_params_file(config_dir() / "paper_disturbed.yaml", over)
    res = simulate(sc)
    assert res.outcome == "complete" and [i for _, i in res.arrivals] == [1, 2, 3, 4, 5] and not res.circling
    assert not res.saturated.any() and np.abs(res.nav_true[:, 5]).max() <= 0.35
    for i, d in enumerate(("surge", "heave", "yaw")):
        assert np.abs(res.d_hat[:, i]).max() <= sc.controller[f"{d}.d_max"] + 1e-9


@pytest.mark.parametrize("setpoint", [0.0, 0.1])
def test_roll_and_pitch_are_stabilised_on_the_6dof_vehicle(setpoint):
    """The 6-DOF paper vehicle at rest, rolled 0.2 rad and pitched 0.15 rad, holding depth and
    heading: with attitude_control both angles settle on their set-points (a pitch set-point of
    0.1 rad held against the restoring moment, which alone would bring it to 0), and the lightly
    damped roll (restoring 243 N m/rad) settles faster than it swings freely."""
    from auv_fsmc.core.scenario import make_plant
    over = {"plant_sim": {"model": "fossen6dof", "initial_euler": [0.2, 0.15, 0.0], "initial_position_ned": [0, 0, 2]},
            "fsmc_controller": {"pitch.setpoint": setpoint}}
    tails = {}
    for on in (True, False):
        over["fsmc_controller"]["attitude_control"] = on
        sc = Scenario.from_params_file(config_dir() / "paper.yaml", over)
        plant = make_plant(sc.plant)
        ctrl = SlidingModeController(controller_config(sc.controller))
        assert ("pitch" in ctrl.dofs) == on
        tail = []
        for k in range(300):
            nav = plant.measure()
            out = ctrl.step(nav, Reference(nav.t, 0.0, 0.0, 2.0, 0.0, 0.0))
            plant.step(out.tau)
            if k >= 150:                 # 15 s on
                tail.append((nav.phi, nav.theta))
        tails[on] = np.array(tail)
    err = np.abs(tails[True] - [0.0, setpoint])
    assert err[-1].max() < 2e-3 and err[-50:].max() < 5e-3
    assert np.abs(tails[False][:, 0]).max() > 5 * np.abs(tails[True][:, 0]).max()
    if setpoint:
        assert np.abs(tails[False][-1, 1]) < 1e-3        # without control the hull rights itself to 0


def test_pitch_control_halves_the_pitch_excursion_of_the_6dof_mission():
    """The disturbed paper route on fossen6dof (FSMC, reference model): the Munk moment of the
    finless hull pitches it as it dives and climbs; the pitch law holds it flatter."""
    from auv_fsmc.core.simulator import simulate
    peak = {}
    for on in (True, False):
        sc = Scenario.from_params_file(config_dir() / "paper_disturbed.yaml", {
            "plant_sim": {"model": "fossen6dof"}, "fsmc_controller": {"attitude_control": on}})
        res = simulate(sc)
        assert res.outcome == "complete"
        peak[on] = np.abs(res.nav_true[:, 5]).max()
    assert peak[True] < 0.6 * peak[False] and peak[True] < 0.15
