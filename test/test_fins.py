"""Fins and the hull's lift (core/fins.py), their allocation, and the REMUS 100's depth-through-pitch
control: checked against Prestero's coefficients, energy, hand computations and closed-loop outcomes."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_fsmc.core.control import ControllerConfig, DofGains, DofModel, SlidingModeController
from auv_fsmc.core.errors import ConfigError
from auv_fsmc.core.failures import failure_reasons
from auv_fsmc.core.fins import Fin, FinBank, lift_wrench, parse_fins, surface_table
from auv_fsmc.core.guidance import Reference
from auv_fsmc.core.models import make_model
from auv_fsmc.core.models.fossen6dof import _coriolis
from auv_fsmc.core.nav import NavState
from auv_fsmc.core.paths import config_dir
from auv_fsmc.core.scenario import Scenario
from auv_fsmc.core.simulator import simulate
from auv_fsmc.core.thrusters import Allocator
from auv_fsmc.core.vehicle import load_vehicle

REMUS = load_vehicle(config_dir() / "vehicles/remus100.yaml")
MODEL = make_model("fossen6dof", REMUS)


def hydro(nu, delta=(0.0, 0.0)):
    """The hydrodynamic generalized force, M nu' + C_RB(nu) nu at eta = 0 (level, neutral: g = 0), no thrust."""
    x = (0.0,) * 6 + tuple(nu)
    return (MODEL.M @ np.asarray(MODEL.deriv(0.0, x, (0.0,) * 6, (0.0,) * 6, delta=delta))[6:]
            + np.asarray(_coriolis(MODEL._MRB, tuple(nu))))


def d_dnu(j, i, u=1.0, h=1e-7):
    """d(force i)/d(nu_j) at nu = (u, 0, ...), central (the quadratic drag |x|x leaves D h: 1.3e-4 for Y_vv)."""
    e = np.zeros(6)
    e[0], e[j] = u, h
    lo = e.copy()
    lo[j] = -h
    return (hydro(e)[i] - hydro(lo)[i]) / (2 * h)


@pytest.mark.parametrize("name,j,i,value", [
    ("Y_uv", 1, 1, -28.6), ("Z_uw", 2, 2, -28.6), ("M_uw", 2, 4, 24.0), ("N_uv", 1, 5, -24.0),
    # the body lift takes the CB's flow (flow_at: cb), as Prestero's: no r or q term of its own
    ("Y_ur", 5, 1, 5.22), ("Z_uq", 4, 2, -5.22), ("N_ur", 5, 5, -2.00), ("M_uq", 4, 4, -2.00),
])
def test_linearised_hull_and_fin_lift_are_prestero_s_combined_coefficients(name, j, i, value):
    """The 6-DOF model (C_A's Munk moment from the added mass, plus the hull's and the fins' lift)
    linearised about 1 m/s has Prestero's (2001) combined lift terms to their printed precision."""
    assert d_dnu(j, i) == pytest.approx(value, abs=0.02), name


def test_the_fin_pairs_damp_roll():
    """Each pair's halves at +-s meet a roll rate with opposite flows: K_p = -L s^2 |u| per pair more than
    the same pairs lumped on the axis (their pitch and yaw terms are the lumped ones: the tests above)."""
    import dataclasses
    lumped = make_model("fossen6dof", dataclasses.replace(REMUS, fins=tuple(dataclasses.replace(f, span_offset=0.0)
                                                                             for f in REMUS.fins)))
    s = REMUS.fins[0].span_offset

    def k_p(model, u, h=1e-4):
        f = [model.M @ np.asarray(model.deriv(0.0, (0.0,) * 6 + (u, 0.0, 0.0, k * h, 0.0, 0.0), (0.0,) * 6,
                                               (0.0,) * 6))[6:] for k in (1, -1)]
        return (f[0][3] - f[1][3]) / (2 * h)
    for u in (1.0, 2.0):
        assert k_p(MODEL, u) - k_p(lumped, u) == pytest.approx(-(9.64 + 9.64) * s * s * u, rel=1e-6)


@pytest.mark.parametrize("fin,i,value", [(0, 1, 9.64), (0, 5, -6.15), (1, 2, -9.64), (1, 4, -6.15)],
                         ids=["Y_uudr", "N_uudr", "Z_uuds", "M_uuds"])
def test_fin_deflection_gives_prestero_s_control_derivatives(fin, i, value):
    for u in (1.0, 1.5):
        delta = [0.0, 0.0]
        delta[fin] = 0.01
        f = hydro((u, 0, 0, 0, 0, 0), delta)[i] - hydro((u, 0, 0, 0, 0, 0))[i]
        assert f / (u * u * 0.01) == pytest.approx(value, abs=0.01)


finite = st.floats(-3.0, 3.0, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(st.lists(finite, min_size=6, max_size=6), st.lists(finite, min_size=3, max_size=3),
       st.lists(finite, min_size=3, max_size=3).filter(lambda n: math.hypot(*n) > 0.1), st.floats(0.0, 50.0))
def test_undeflected_surfaces_never_give_energy(nu, r, n, L):
    """F . v_s = -L |u_s| v_n^2 <= 0: without deflection a surface only dissipates, at any flow."""
    k = math.hypot(*n)
    table, _ = surface_table([Fin("s", tuple(r), tuple(a / k for a in n), L)])
    wrench = lift_wrench(table, nu, (0.0,))
    assert float(np.dot(wrench, nu)) <= 1e-9 * (1.0 + L)


def test_fast_path_equals_matrix_form_with_deflected_fins():
    rng = np.random.default_rng(5)
    for _ in range(200):
        x = np.concatenate([rng.normal(size=3), rng.uniform(-1.2, 1.2, 3), rng.normal(size=6)])
        tau, d, vc = rng.normal(size=6) * 5, rng.normal(size=6), rng.normal(size=3) * 0.3
        delta = rng.normal(size=2) * 0.2
        np.testing.assert_allclose(MODEL.deriv(0.0, tuple(x), tuple(tau), tuple(d), tuple(vc), delta=tuple(delta)),
                                   MODEL.deriv_matrix(0.0, x, tau, d, vc, delta=delta), rtol=1e-10, atol=1e-10)


def test_fin_servo_clips_lags_and_rate_limits():
    bank = FinBank(REMUS.fins)
    mean = bank.step([1.0, -0.01], 0.1)
    # rudder: clipped to 0.2374, lag 0.1 s would move 0.150 in 0.1 s, the rate limit 0.7 rad/s allows 0.07
    assert bank.delta[0] == pytest.approx(0.07) and mean[0] == pytest.approx(0.035)
    # stern plane: inside the rate limit, the exact first-order step and its mean over the step
    a = math.exp(-1.0)
    assert bank.delta[1] == pytest.approx(-0.01 * (1 - a)) and mean[1] == pytest.approx(-0.01 * (1 - (1 - a)))
    for _ in range(50):
        bank.step([1.0, 1.0], 0.1)
    assert np.all(bank.delta == pytest.approx(0.2374))


@pytest.mark.parametrize("bad,needle", [
    ({"normal": [0.0, 1.0, 1.0]}, "unit vector"), ({"lift_slope": -1.0}, "lift_slope"),
    ({"angle_max": 0.0}, "angle_max"), ({"rate_max": math.nan}, "rate_max"), ({"span": 0.1}, "unknown key 'span'"),
    ({"position": [0.0, 0.0]}, "position"), ({"span_offset": -0.1}, "span_offset"),
    ({"span_offset": math.nan}, "span_offset"), ({"span_ofset": 0.1}, "did you mean 'span_offset'"),
    ({"normal": [1.0, 0.0, 0.0], "span_offset": 0.1}, "normal across the hull"),
])
def test_a_bad_fin_entry_is_named(bad, needle):
    fin = {"name": "rudder", "position": [-0.6, 0.0, 0.0], "normal": [0.0, 1.0, 0.0], "lift_slope": 9.6,
           "angle_max": 0.2, "rate_max": 0.7}
    with pytest.raises(ConfigError, match=needle):
        parse_fins([{**fin, **bad}])


WEIGHT = (1.0, 1e-3, 1e-3, 1e-3, 1.0, 1.0)


def test_fin_allocation_is_the_weighted_least_squares_by_hand():
    """Propeller for X, rudder for N, stern planes for M: per fin the weighted least squares of its moment
    against its side force, delta = N N_d / (N_d^2 + q_Y Y_d^2), with N_d = N_uudr u^2, Y_d = Y_uudr u^2."""
    alloc = Allocator(REMUS.thrusters, WEIGHT, REMUS.fins)
    for u in (1.0, 1.5, 2.0):
        cmd, made = alloc.allocate((3.0, 0.0, 0.0, 0.0, 0.4, -0.3), u)
        Nd, Yd = -6.15 * u * u, 9.64 * u * u
        k = 1e-3 * (-0.1407) ** 2    # the propeller's torque K is given up too, at weight 1e-3
        assert cmd[0] == pytest.approx(3.0 / (1.0 + k), rel=1e-3)
        assert cmd[1] == pytest.approx(-0.3 * Nd / (Nd * Nd + 1e-3 * Yd * Yd), rel=1e-3)
        assert cmd[2] == pytest.approx(0.4 * Nd / (Nd * Nd + 1e-3 * Yd * Yd), rel=1e-3)
        assert made[4] == pytest.approx(0.4, rel=1e-2) and made[5] == pytest.approx(-0.3, rel=1e-2)
    cmd, made = alloc.allocate((3.0, 0.0, 0.0, 0.0, 0.4, -0.3), 0.0)      # no flow: the fins can do nothing
    assert cmd[1] == 0.0 and cmd[2] == 0.0 and made[4] == 0.0


def test_fin_allocation_saturates_at_the_angle_limit_and_reports_what_it_made():
    alloc = Allocator(REMUS.thrusters, WEIGHT, REMUS.fins)
    cmd, made = alloc.allocate((3.0, 0.0, 0.0, 0.0, 0.0, 5.0), 1.5)
    assert cmd[1] == pytest.approx(-0.2374) and abs(cmd[2]) < 1e-6
    assert made[5] == pytest.approx(6.15 * 2.25 * 0.2374, rel=1e-3)


def _pinv_allocation(alloc, tau, u):
    """The weighted pseudo-inverse of B(u) computed afresh by SVD (the definition; no bounds)."""
    q, w = alloc._q, alloc._w
    B = alloc.matrix(u)
    return (np.linalg.pinv((q[:, None] * B) / np.sqrt(w)[None, :]) @ (q * np.asarray(tau))) / np.sqrt(w)


@given(st.floats(0.05, 3.0), st.booleans(), st.lists(st.floats(-0.05, 0.05), min_size=6, max_size=6),
       st.booleans())
@settings(max_examples=100, deadline=None)
def test_the_pinv_computed_once_is_the_pseudo_inverse_at_every_speed(speed, astern, tau, redundant):
    """(A0 S)^+ = S^-1 A0^+ for the REMUS's independent propeller, rudder and stern planes; a layout with a second
    rudder where the first is (a column parallel to its) takes the SVD at each u. Either way: the definition, to
    1e-9."""
    rudder = REMUS.fins[0]
    fins = REMUS.fins + ((Fin("rudder2", rudder.position, rudder.normal, 5.0, 0.3, 1.0),) if redundant else ())
    alloc = Allocator(REMUS.thrusters, WEIGHT, fins)
    assert (alloc._scaled is None) == redundant
    u = -speed if astern else speed
    tau = np.asarray(tau) * u * u               # what the fins can make grows with u^2: inside their limits
    f, made = alloc.allocate(tau, u)
    assert alloc.saturated == 0
    ref = _pinv_allocation(alloc, tau, u)
    np.testing.assert_allclose(f, ref, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(made, alloc.matrix(u) @ ref, rtol=1e-9, atol=1e-12)


def pitch_controller(**kw):
    g = DofGains(lam=1.0, k=1.5, phi=0.106, theta=13.1, tau_max=3.3, d_max=3.0)
    model = {d: DofModel(10.0, 1.0) for d in ("surge", "heave", "yaw")}
    model["pitch"] = DofModel(8.33, 9.4, 5.86)
    cfg = ControllerConfig(mode="smc_tanh", gains={d: g for d in ("surge", "heave", "yaw", "pitch")}, model=model,
                           depth_control="pitch", depth_lookahead=5.0, pitch_max=0.35, **kw)
    return SlidingModeController(cfg)


def nav_at(z, theta=0.0, u=1.5):
    return NavState(0.0, 0.0, 0.0, z, 0.0, theta, 0.0, u, 0.0, 0.0, 0.0, 0.0, 0.0)


def test_the_vertical_line_of_sight_by_hand():
    """theta_d = atan(z~ / Delta) - asin(z_d' / U), clipped to theta_max; heave gets no force, reports z~."""
    ref = Reference(t=0.0, psi_d=0.0, r_d=0.0, z_d=4.0, z_dot_d=0.2, u_d=1.5)
    out = pitch_controller().step(nav_at(5.0, theta=0.01), ref)
    theta_d = math.atan(1.0 / 5.0) - math.asin(0.2 / 1.5)
    assert out.dofs["pitch"].error == pytest.approx(0.01 - theta_d, abs=1e-12)
    assert out.dofs["heave"].error == pytest.approx(1.0) and out.dofs["heave"].tau == 0.0
    assert out.tau[2] == pytest.approx(0.0, abs=1e-12)
    # too deep by 10 m: theta_c = atan(2) = 1.107, beyond the knee 0.7 theta_L: theta_d = a + (theta_L - a)
    # tanh((theta_c - a) / (theta_L - a)), theta_L = theta_max - phi / lam = 0.35 - 0.106 = 0.244 (no fin limit)
    out = pitch_controller().step(nav_at(14.0), Reference(t=0.0, psi_d=0.0, r_d=0.0, z_d=4.0, z_dot_d=0.0, u_d=1.5))
    L = 0.35 - 0.106
    a = 0.7 * L
    assert out.dofs["pitch"].error == pytest.approx(-(a + (L - a) * math.tanh((math.atan(2.0) - a) / (L - a))),
                                                    abs=1e-12)
    assert out.tau[4] > 0.0      # a nose-up moment


def test_the_pitch_reference_never_leaves_its_limit_and_is_continuous():
    """theta_d = shape(theta_c) stays inside +-theta_L for any line-of-sight command, equals theta_c up to the knee,
    and its slope is continuous there (a clip would jump from 1 to 0)."""
    c = pitch_controller()
    L = c.pitch_limit(1.5)
    ref = Reference(t=0.0, psi_d=0.0, r_d=0.0, z_d=4.0, z_dot_d=0.0, u_d=1.5)

    def theta_d(z):
        return -c.pitch_reference(nav_at(z), ref, 1.5)[0]
    zs = np.linspace(-200.0, 200.0, 4001)
    th = np.array([theta_d(4.0 + dz) for dz in zs])
    assert np.abs(th).max() <= L + 1e-12 and np.abs(th).max() > 0.99 * L
    for dz in (0.1, 0.5):                          # inside the knee: the line of sight itself
        assert theta_d(4.0 + dz) == pytest.approx(math.atan(dz / 5.0), abs=1e-12)
    knee = 5.0 * math.tan(0.7 * L)                 # the slope d theta_d / d z on either side of the knee
    h = 1e-6
    left = (theta_d(4.0 + knee - h) - theta_d(4.0 + knee - 2 * h)) / h
    right = (theta_d(4.0 + knee + 2 * h) - theta_d(4.0 + knee + h)) / h
    assert right == pytest.approx(left, rel=1e-3)


def test_the_pitch_limit_follows_what_the_stern_planes_can_hold():
    """With fin_moment the limit is asin(0.7 c u^2 / (z_g W)) where that is below theta_max - phi/lam: the fins spend
    at most 70 % of their moment holding the pitch against the restoring moment (5.86 N m per sin theta)."""
    c = pitch_controller(fin_moment=(1.46, 1.46))
    for u in (0.6, 0.8, 1.0):
        assert c.pitch_limit(u) == pytest.approx(math.asin(0.7 * 1.46 * u * u / 5.86), rel=1e-12)
    assert c.pitch_limit(2.0) == pytest.approx(0.35 - 0.106)      # the fins can hold more: theta_max's margin binds
    assert pitch_controller().pitch_limit(0.3) == pytest.approx(0.35 - 0.106)    # no fin limit: speed plays no part


def test_moment_limits_fins_bound_pitch_and_yaw_each_by_its_own_fins():
    """Pitch takes the stern planes' coefficient, yaw the rudder's (a swapped index fails this)."""
    ref = Reference(t=0.0, psi_d=1.0, r_d=0.0, z_d=4.0, z_dot_d=0.0, u_d=1.5)
    out = pitch_controller(fin_moment=(0.5, 2.0)).step(nav_at(14.0, u=0.5), ref)
    assert abs(out.dofs["pitch"].tau) == pytest.approx(0.5 * 0.25)
    assert abs(out.dofs["yaw"].tau) == pytest.approx(2.0 * 0.25)
    # the shipped vehicle file: 1.46 N m per (m/s)^2 for each pair, as docs/control.md derives
    cfg = Scenario.from_params_file(config_dir() / "remus_survey.yaml").build()[2].cfg
    assert cfg.fin_moment == pytest.approx((9.64 * 0.638 * 0.2374,) * 2, rel=1e-9)


def test_moment_limits_fins_follow_the_speed_squared():
    c = pitch_controller(fin_moment=(1.46, 1.46))
    ref = Reference(t=0.0, psi_d=1.0, r_d=0.0, z_d=4.0, z_dot_d=0.0, u_d=1.5)
    free = pitch_controller().step(nav_at(14.0, u=2.0), ref)     # the law's own command: about 1.5 N m
    for u in (0.3, 0.8):
        out = c.step(nav_at(14.0, u=u), ref)
        assert abs(out.dofs["pitch"].tau) == pytest.approx(1.46 * u * u) and out.dofs["pitch"].saturated
        assert abs(out.dofs["yaw"].tau) == pytest.approx(1.46 * u * u) and out.dofs["yaw"].saturated
    out = pitch_controller(fin_moment=(1.46, 1.46)).step(nav_at(14.0, u=2.0), ref)    # 5.8 N m allowed: not binding
    assert out.dofs["pitch"].tau == free.dofs["pitch"].tau and not out.dofs["pitch"].saturated



def test_with_roll_and_pitch_stabilised_the_fins_bound_pitch_and_yaw_and_not_roll():
    """attitude_control (surge, heave, yaw, roll, pitch) with moment_limits fins and gain_speed: pitch takes the
    stern planes' limit c u^2, yaw the rudder's, roll its own tau_max (the fins make no roll moment), and only yaw
    and pitch have their k scheduled with the speed (the controller once picked these by DOF position, which gave
    roll the stern planes' limit and pitch the rudder's)."""
    g = DofGains(lam=1.0, k=6.0, phi=0.106, theta=13.1, tau_max=3.3, d_max=3.0)
    dofs = ("surge", "heave", "yaw", "roll", "pitch")
    model = {d: DofModel(10.0, 1.0) for d in dofs}

    def ctl(**kw):
        return SlidingModeController(ControllerConfig(mode="smc_tanh", gains=dict.fromkeys(dofs, g), model=model,
                                                      attitude=True, **kw))
    nav = NavState(0.0, 0.0, 0.0, 4.0, 0.4, -0.3, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0)    # rolled and pitched, slow
    ref = Reference(t=0.0, psi_d=1.0, r_d=0.0, z_d=4.0, z_dot_d=0.0, u_d=1.5)
    out = ctl(fin_moment=(0.5, 2.0), gain_speed=1.5).step(nav, ref).dofs
    free = ctl().step(nav, ref).dofs
    assert abs(out["pitch"].tau) == pytest.approx(0.5 * 0.25) and out["pitch"].saturated
    assert abs(out["yaw"].tau) == pytest.approx(2.0 * 0.25) and out["yaw"].saturated
    assert abs(free["roll"].tau) == pytest.approx(3.3) and out["roll"].tau == free["roll"].tau
    mild = NavState(0.0, 0.0, 0.0, 4.0, 0.01, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0)   # inside the boundary layer
    sched = ctl(gain_speed=1.5).step(mild, ref).dofs
    assert sched["roll"].tau == ctl().step(mild, ref).dofs["roll"].tau      # roll's k is not scheduled

def run(name, **ov):
    sc = Scenario.from_params_file(config_dir() / name, ov)
    return sc, simulate(sc)


def assert_good_remus_flight(sc, r):
    """What flying the survey well means: every waypoint inside its sphere, |roll| <= 0.2 rad, pitch
    within pitch.max, never above 2.5 m (the route is at 3-8 m), fin commands within their angle and the
    servo within its rate, and no failure of core/failures.py (saturation, steady RMS, circling)."""
    R = sc.guidance["acceptance_radius"]
    assert r.complete and not r.misses and len(r.arrival_distances) == len(sc.guidance["waypoints"]) // 3 - 1
    assert all(d <= R for _, d in r.arrival_distances)
    assert np.abs(r.nav_true[:, 4]).max() <= 0.2
    assert np.abs(r.nav_true[:, 5]).max() <= sc.controller["pitch.max"]
    assert r.nav_true[:, 3].min() >= 2.5
    lim = np.array([f.angle_max for f in REMUS.fins])
    assert np.all(np.abs(r.fin_cmd) <= lim + 1e-12) and np.all(np.abs(r.fin_angle) <= lim + 1e-12)
    rate = np.array([f.rate_max for f in REMUS.fins])
    assert np.all(np.abs(np.diff(r.fin_angle, axis=0)) <= rate * sc.plant["dt"] + 1e-12)
    assert np.all((r.thrust_cmd >= -2.0) & (r.thrust_cmd <= 10.0))
    assert failure_reasons(r.metrics()) == []


@pytest.mark.parametrize("name", ["remus_survey.yaml", "remus_survey_disturbed.yaml"])
def test_remus_flies_the_survey_on_its_fins(name):
    sc, r = run(name)
    assert_good_remus_flight(sc, r)
    m = r.metrics()         # the depth channel's effort is the pitch moment M, the body Z is no command
    assert m["effort_components"] == ["X", "M", "N"]
    assert m["heave"]["max_abs_tau"] == pytest.approx(np.abs(r.tau[:-1, 4]).max(), rel=1e-12)


@pytest.mark.parametrize("mode", ["smc_tanh", "pid"])
def test_the_other_continuous_laws_fly_the_disturbed_survey_too(mode):
    """On the REMUS the paper's heave disturbance is a force the depth loop meets through pitch, outside the
    pitch law's fuzzy estimate: SMC-tanh and the PID with the same k/phi fly the disturbed survey as well as
    FSMC does (docs/control.md, "Depth through pitch"; `make study` has the numbers)."""
    sc, r = run("remus_survey_disturbed.yaml", fsmc_controller={"mode": mode})
    assert_good_remus_flight(sc, r)


def test_a_flipped_stern_plane_is_caught():
    """A plausible one-line bug (the stern planes' normal the wrong way) fails the closed-loop test."""
    import dataclasses
    sc = Scenario.from_params_file(config_dir() / "remus_survey.yaml")
    plant, guidance, controller = sc.build()
    flipped = dataclasses.replace(REMUS.fins[1], normal=(0.0, 0.0, 1.0))
    v = dataclasses.replace(REMUS, fins=(REMUS.fins[0], flipped))
    plant.model = make_model("fossen6dof", v)
    plant._deriv = plant.model.deriv
    r = simulate(sc, t_max=200.0, objects=(plant, guidance, controller))
    with pytest.raises(AssertionError):
        assert_good_remus_flight(sc, r)


@pytest.mark.parametrize("doc,needle", [
    ({"hull_lift": {"lift_slope": "big", "x_cp": -0.2}}, "lift_slope = 'big'"),
    ({"hull_lift": {"lift_slope": 19.0, "x_cg": -0.2}}, "unknown key 'x_cg'"),
    ({"hull_lift": {"lift_slope": 19.0}}, "x_cp"),
    ({"thrusters": [{"name": "p", "position": [0, 0, 0], "direction": [1, 0, 0], "f_min": -1.0, "f_max": 1.0,
                     "rate_max": 1.0, "time_constant": 0.1, "torque_per_thrust": math.inf}]}, "torque_per_thrust"),
])
def test_a_bad_lift_or_propeller_entry_in_a_vehicle_file_is_named(doc, needle):
    from auv_fsmc.core.vehicle import parse_vehicle
    import yaml
    base = yaml.safe_load((config_dir() / "vehicles/remus100.yaml").read_text())
    with pytest.raises(ConfigError, match=needle):
        parse_vehicle({**base, **doc})


def test_fins_need_a_6dof_vehicle():
    from auv_fsmc.core.vehicle import parse_vehicle
    semi = {"semi_decoupled": dict(m_u=82.5, m_v=226.0, m_w=226.0, m_r=10.84, c_u=226.0, c_v=82.5, c_r=133.5,
                                   d_u=100.0, d_v=215.0, d_w=215.0, d_r=9.0)}
    with pytest.raises(ConfigError, match="need the 6-DOF model"):
        parse_vehicle({**semi, "hull_lift": {"lift_slope": 10.0, "x_cp": 0.0}})


@pytest.mark.parametrize("ov,needle", [
    ({"fsmc_controller": {"moment_limits": "fins"}}, "moment_limits = 'fins' is not allowed"),
    ({"fsmc_controller": {"moment_limits": "fin"}}, "moment_limits = 'fin' is not allowed"),
    ({"fsmc_controller": {"depth.lookahead": 0.0}}, "depth.lookahead = 0.0 is not allowed"),
    ({"fsmc_controller": {"depth.lookahead": math.nan}}, "depth.lookahead = nan is not allowed"),
    ({"fsmc_controller": {"depth.min_speed": 1e9}}, "depth.min_speed = 1000000000.0 is not allowed"),
    ({"fsmc_controller": {"depth.lookahed": 5.0}}, "did you mean 'depth.lookahead'"),
    ({"thruster_allocator": {"actuation": "fins"}}, "actuation = 'fins' is not allowed"),
    ({"plant_sim": {"actuation": "thrusters_and_fins", "model": "fossen6dof", "vehicle_file": "vehicles/remus100.yaml"},
      "thruster_allocator": {"actuation": "thrusters"}}, "must agree"),
])
def test_inconsistent_fin_settings_are_refused_with_a_clear_error(ov, needle):
    with pytest.raises(ConfigError, match=needle):
        Scenario.from_params_file(config_dir() / "paper.yaml", ov).build()


@pytest.mark.parametrize("u", [1.5, 0.4])
def test_a_fin_in_reverse_flow_lifts_the_other_way(u):
    """Lift is L |u| (u delta - n . v): backwards through the water a deflected fin pushes along -n.
    By hand for one half at the CB axis, and the allocator's effectiveness is the same odd function."""
    from auv_fsmc.core.fins import effectiveness
    for fin in REMUS.fins:
        table, _ = surface_table([fin])
        d = 0.1
        fwd = np.array(lift_wrench(table, (u, 0, 0, 0, 0, 0), [d] * len(table)))
        back = np.array(lift_wrench(table, (-u, 0, 0, 0, 0, 0), [d] * len(table)))
        by_hand = sum(L * u * u * d * np.concatenate((n, np.cross(r, n))) for r, n, L in fin.halves())
        np.testing.assert_allclose(fwd, by_hand, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(back, -by_hand, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(effectiveness(fin, -u), -effectiveness(fin, u), rtol=1e-12)
        np.testing.assert_allclose(effectiveness(fin, u) * d, by_hand, rtol=1e-12, atol=1e-12)


# Surveys over the REMUS's speed range: 80 m lines 30 m apart with depth changes of 7-8 m per line (3 -> 10 -> 3
# -> 11 m). The spheres are 5 m (as MSS's REMUS example): Prestero's REMUS turns on 6-9 m circles at full to
# half rudder (test_remus_prestero.py), so a 90 degree corner in a current cannot be turned inside 3 m of it.
SURVEY = [0.0, 0.0, 3.0, 80.0, 0.0, 10.0, 80.0, 30.0, 10.0, 0.0, 30.0, 3.0, 0.0, 60.0, 3.0, 80.0, 60.0, 11.0]
NO_FLOW_START = 15.0      # s: from rest the fins have no flow, and the laws saturate until the vehicle moves


def survey(U, current=(0.0, 0.0), start=None):
    start = [0.0] * 6 if start is None else start
    return run("remus_survey.yaml", los_guidance={"waypoints": SURVEY, "cruise_speed": U, "acceptance_radius": 5.0,
                                                  "ilos_sigma": 0.3},
               plant_sim={"current_ned": [*current, 0.0], "initial_velocity": start})


def assert_good_speed_range_flight(sc, r, surge_saturation=0.05):
    """Every waypoint in its sphere, |roll| <= 0.2 rad, |pitch| within pitch.max, never shallower than 2.5 m, the
    steady depth and heading RMS within core/failures.py's bounds, no circling; pitch and yaw saturated at most 5 %
    of the time once the vehicle has flow (after NO_FLOW_START), surge at most `surge_saturation`."""
    assert r.complete and not r.misses and len(r.arrival_distances) == len(SURVEY) // 3 - 1
    assert all(d <= 5.0 for _, d in r.arrival_distances)
    assert np.abs(r.nav_true[:, 4]).max() <= 0.2
    assert np.abs(r.nav_true[:, 5]).max() <= sc.controller["pitch.max"]
    assert r.nav_true[:, 3].min() >= 2.5
    assert set(failure_reasons(r.metrics())) <= {"saturation"}
    moving = r.t > NO_FLOW_START
    assert r.saturated[moving, 1].mean() <= 0.05 and r.saturated[moving, 2].mean() <= 0.05
    assert r.saturated[:, 0].mean() <= surge_saturation


@pytest.mark.parametrize("U", [1.0, 1.5])
def test_fsmc_flies_surveys_across_the_speed_range(U):
    assert_good_speed_range_flight(*survey(U))


def test_fsmc_flies_the_survey_at_2_m_s_on_a_roll_limited_thrust():
    """At 2.0 m/s the drag takes 6.5 N of the 7 N that surge.tau_max allows (above it the propeller's torque,
    Prestero's K_prop / X_prop = -0.1407 N m/N, would roll the vehicle past 0.2 rad): surge saturates while it
    accelerates out of the turns, and the steady lines are still flown at 2.0 m/s."""
    sc, r = survey(2.0)
    assert_good_speed_range_flight(sc, r, surge_saturation=0.15)
    line = (r.t > 40.0) & (np.abs(r.ref[:, 4] - 2.0) < 0.01)          # u_d at cruise: the straight lines
    assert line.sum() > 100 and np.abs(r.nav_true[line, 7] - 2.0).mean() < 0.05


@pytest.mark.parametrize("current", [(0.3, 0.0), (0.0, 0.3), (-0.212, 0.212)], ids=["north", "east", "north-west"])
@pytest.mark.parametrize("U", [1.0, 1.5, 2.0])
def test_fsmc_flies_the_survey_from_rest_in_a_current(U, current):
    """From rest in a 0.3 m/s current (along, across and diagonal to the lines), with the observer's
    water-relative velocity (water.observer) and c_hat in the law: the same bounds (at 2.0 m/s surge on its
    roll-limited thrust, as above)."""
    assert_good_speed_range_flight(*survey(U, current), surge_saturation=0.15 if U == 2.0 else 0.05)


def test_gain_speed_scales_the_fin_laws_k_with_the_speed():
    """gain_speed 1.5: at 3.0 m/s the yaw and pitch laws act with twice their k (the commands of a controller given
    2k without the schedule), at 0.2 m/s with k max(0.2, 0.5) / 1.5 = k / 3; surge keeps its own k."""
    ref = Reference(t=0.0, psi_d=0.3, r_d=0.0, z_d=4.0, z_dot_d=0.0, u_d=1.0)
    for u, factor in ((3.0, 2.0), (0.2, 1.0 / 3.0)):
        sched = pitch_controller(gain_speed=1.5).step(nav_at(5.0, u=u), ref)
        plain = pitch_controller()
        for d in ("yaw", "pitch"):
            plain.cfg.gains[d] = DofGains(lam=1.0, k=1.5 * factor, phi=0.106, theta=13.1, tau_max=3.3, d_max=3.0)
        plain.cfg = plain.cfg
        want = plain.step(nav_at(5.0, u=u), ref)
        for d in ("yaw", "pitch", "surge"):
            assert sched.dofs[d].tau == pytest.approx(want.dofs[d].tau if d != "surge" else
                                                      pitch_controller().step(nav_at(5.0, u=u), ref).dofs[d].tau)


def test_damping_feedforward_reference_takes_the_drag_on_the_reference_rate():
    """X_hat |x_d'| x_d' with x_d' = x' - x~': a pitch rate of 0.2 rad/s against a reference rate of 0 puts no drag
    term in the command (the measured rate would put 9.4 * 0.04 = 0.376 N m there)."""
    ref = Reference(t=0.0, psi_d=0.0, r_d=0.0, z_d=5.0, z_dot_d=0.0, u_d=1.5)
    nav = NavState(0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 1.5, 0.0, 0.0, 0.0, 0.2, 0.0)
    measured = pitch_controller().step(nav, ref).dofs["pitch"].tau
    reference = pitch_controller(damping_feedforward="reference").step(nav, ref).dofs["pitch"].tau
    assert measured - reference == pytest.approx(9.4 * 0.2 * 0.2, rel=1e-9)
