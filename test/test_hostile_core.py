"""Hostile values against the ROS-free core: stamps, modes, a plant that stays finite for any
finite command, a law that never learns a NaN, configuration typos (no rclpy needed)."""
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_fsmc.core import params as P
from auv_fsmc.core.control import NonFiniteLaw
from auv_fsmc.core.errors import ConfigError
from auv_fsmc.core.guidance import Reference
from auv_fsmc.core.modes import TRANSITIONS, Event, Mode, next_mode
from auv_fsmc.core.paths import config_dir
from auv_fsmc.core.scenario import Scenario, make_controller, make_plant
from auv_fsmc.core.simulator import simulate
from auv_fsmc.core.stamps import NS, Stamp, StampGate
from auv_fsmc.core.vehicle import parse_vehicle
from helpers import nav

# -- stamps -------------------------------------------------------------------------------


def test_one_far_future_stamp_does_not_lock_the_stream_out():
    g = StampGate(max_jump_s=10.0)
    for k in range(1, 6):
        assert g.classify(k * NS // 10) is Stamp.NEW
        g.accept(k * NS // 10)
    assert g.classify((2**31 - 1) * NS) is Stamp.JUMP          # rejected, and the time base stays
    assert g.classify(6 * NS // 10) is Stamp.NEW
    assert g.classify(5 * NS // 10) is Stamp.REPEAT
    assert g.classify(4 * NS // 10) is Stamp.BACKWARDS


def test_a_stamp_is_used_only_once_accepted():
    """A message whose content is rejected never calls accept: its stamp moves nothing."""
    g = StampGate()
    g.accept(NS)
    assert g.classify(2 * NS) is Stamp.NEW        # (content found bad: not accepted)
    assert g.classify(NS + NS // 2) is Stamp.NEW
    assert g.last == NS


def test_a_consistent_stream_is_adopted_after_resync_count_rejections():
    """The first message was the bad one (or the source restarted): after 10 rejected stamps that
    agree with each other, that stream is the time base."""
    g = StampGate(max_jump_s=10.0, resync_count=10)
    g.accept((2**31 - 1) * NS)
    verdicts = []
    for k in range(1, 11):
        v = g.classify(k * NS // 10)
        verdicts.append(v)
        if v is Stamp.NEW:
            g.accept(k * NS // 10)
    assert verdicts[:9] == [Stamp.BACKWARDS] * 9 and verdicts[9] is Stamp.NEW
    assert g.last == NS and g.resyncs == 1
    assert g.classify(NS + NS // 10) is Stamp.NEW


def test_inconsistent_rejections_never_resync():
    """Rejected stamps that never form a stream (each far from every other) are never adopted."""
    g = StampGate(max_jump_s=1.0, resync_count=3)
    g.accept(100 * NS)
    for s in (1, 50, 12, 60, 23, 70, 34, 80):
        assert g.classify(s * NS) is Stamp.BACKWARDS
    assert g.last == 100 * NS and g.resyncs == 0


def test_stray_rejections_do_not_reset_a_restart_in_progress():
    """A plant restarted from t = 0 while a stale message (an old stamp) comes now and then: the
    restart is still adopted after resync_count of its own stamps (stray rejections used to reset
    the count, and the controller stayed without odometry for 12 s)."""
    g = StampGate(max_jump_s=10.0, resync_count=10)
    g.accept(40 * NS)
    verdicts = []
    for k in range(10):
        if k % 3 == 0:
            assert g.classify(999 * NS) is Stamp.JUMP       # stray
        verdicts.append(g.classify(k * NS // 10))
    assert verdicts[-1] is Stamp.NEW and g.resyncs == 1 and g.backwards_resyncs == 1


def test_a_forged_stream_is_never_adopted_while_the_real_one_flows():
    """With receive times: a burst of ten stamps 1000 s ahead, then one every 0.5 s, while the real
    stream goes on at 10 Hz: nothing forged is adopted, every real stamp is."""
    g = StampGate(max_jump_s=10.0, resync_count=10, resync_time=1.0)
    g.accept(0)
    t, fake, real_ok = 0.0, 1000 * NS, 0
    for k in range(10):                              # the burst, within a millisecond
        assert g.classify(fake + k * NS // 10, now=t + k * 1e-4) is Stamp.JUMP
    for k in range(1, 201):                          # 20 s of the real stream, a forged one each 0.5 s
        t = k * 0.1
        if k % 5 == 0:
            assert g.classify(fake + (10 + k) * NS // 10, now=t) is Stamp.JUMP
        ns = k * NS // 10
        if g.classify(ns, now=t) is Stamp.NEW:
            g.accept(ns)
            real_ok += 1
    assert real_ok == 200 and g.resyncs == 0 and g.last == 20 * NS


def test_one_old_stamp_sent_ten_times_at_once_moves_nothing():
    g = StampGate(max_jump_s=10.0, resync_count=10, resync_time=1.0)
    g.accept(300 * NS)
    assert all(g.classify(5 * NS, now=1.0 + k * 1e-3) is Stamp.BACKWARDS for k in range(10))
    assert g.last == 300 * NS and g.resyncs == 0
    # a restarted lock-step plant re-sends its first odometry every 0.1 s: adopted after 1 s
    verdicts = [g.classify(0, now=2.0 + 0.1 * k) for k in range(12)]
    assert Stamp.NEW in verdicts and g.resyncs == 1


# -- modes --------------------------------------------------------------------------------

# Every (mode, event) pair, written out by hand from the README's mode table (not from TRANSITIONS,
# which would assert the table equal to itself).
W, T, S, N = Mode.WAITING, Mode.TRACKING, Mode.SAFE, Mode.NO_ODOM
USED, BACK, MISSING, STALE = Event.REFERENCE_USED, Event.REFERENCE_BACK, Event.REFERENCE_MISSING, Event.ODOM_STALE
EXPECTED = {
    (W, USED): T, (W, BACK): W, (W, MISSING): S, (W, STALE): W,      # no odometry ever: nothing to command
    (T, USED): T, (T, BACK): T, (T, MISSING): S, (T, STALE): N,      # stale odometry is no_odom, not safe
    (S, USED): T, (S, BACK): T, (S, MISSING): S, (S, STALE): N,
    (N, USED): T, (N, BACK): N, (N, MISSING): S, (N, STALE): N,
}


@pytest.mark.parametrize("pair", list(EXPECTED), ids=[f"{m.value}-{e.name}" for m, e in EXPECTED])
def test_each_transition(pair):
    assert next_mode(*pair) is EXPECTED[pair]


def test_the_table_has_no_pair_the_expectations_lack():
    assert len(EXPECTED) == len(Mode) * len(Event)
    assert set(TRANSITIONS) <= set(EXPECTED)
    with pytest.raises(TypeError):
        next_mode("tracking", Event.ODOM_STALE)


# -- the plant: finite for any finite command ---------------------------------------------

def _plant(**ov):
    return make_plant(Scenario.from_params_file(None, {"plant_sim": ov}).plant)


big = st.floats(-1e308, 1e308, allow_nan=False, allow_infinity=False)


@given(st.lists(st.tuples(*[big] * 6), min_size=1, max_size=20), st.sampled_from(["paper", "fossen6dof"]))
@settings(max_examples=60, deadline=None)
def test_any_finite_command_keeps_the_plant_finite(taus, model):
    p = _plant(model=model)
    for tau in taus:
        p.step(tau)
        assert all(map(math.isfinite, p.x))
        assert all(abs(a) <= m for a, m in zip(p._tau, p.tau_max))   # what was applied is within the limits
    assert p.clipped == sum(any(abs(a) > m for a, m in zip(t, p.tau_max)) for t in taus)


@pytest.mark.parametrize("ov", [{"dt": 1.0}, {"initial_velocity": [100.0, 0.0, 0.0, 0.0, 0.0, 3.0]},
                                {"disturbance": "paper", "disturbance_amplitude": [1e3] * 6},
                                {"model": "fossen6dof", "dt": 1.0},
                                {"model": "fossen6dof", "initial_velocity": [100.0, 0.0, 0.0, 0.0, 0.0, 0.0]}])
def test_the_widest_allowed_values_integrate(ov):
    """Values at the edge of their ranges: RK4 sub-steps keep it stable, and energy does not grow
    from nothing (drag takes a 100 m/s start down to rest)."""
    p = _plant(**ov)
    for k in range(300):
        p.step((300.0, 0.0, -500.0, 0.0, 0.0, 100.0) if k % 20 < 10 else (-300.0, 0.0, 500.0, 0.0, 0.0, -100.0))
        assert all(map(math.isfinite, p.x))
    assert max(abs(v) for v in p.true_nav().as_tuple()[7:]) < 10.0


def test_the_paper_missions_take_no_substep():
    """Sub-steps only where RK4 would be unstable: the paper's missions are integrated exactly as
    before (one RK4 step per dt), and so stay equal to every recorded result."""
    for f in ("paper.yaml", "paper_disturbed.yaml"):
        sc = Scenario.from_params_file(config_dir() / f)
        objs = sc.build()
        assert simulate(sc, objects=objs).complete
        assert objs[0].substeps == 0 and objs[0].clipped == 0


def test_the_state_is_kept_when_a_step_cannot_be_integrated():
    from auv_fsmc.core.plant import PlantDiverged
    p = _plant()
    p.x = p.x[:4] + (1e200,) + p.x[5:]      # no physical state: d |u| u overflows at any step size
    x0 = p.x
    with pytest.raises(PlantDiverged, match="not finite"):
        p.step((0.0,) * 6)
    assert p.x == x0 and p.k == 0


def test_a_vehicle_file_without_limits_gets_finite_ones():
    from auv_fsmc.core.vehicle import DEFAULT_TAU_MAX
    v = parse_vehicle({"semi_decoupled": dict(m_u=1, m_v=1, m_w=1, m_r=1, c_u=0, c_v=0, c_r=0, d_u=1, d_v=1, d_w=1,
                                              d_r=1)})
    assert v.tau_max == (DEFAULT_TAU_MAX,) * 6
    with pytest.raises(ConfigError, match="actuator_limits.Z = -1.0 is not allowed"):
        parse_vehicle({"semi_decoupled": dict(m_u=1, m_v=1, m_w=1, m_r=1, c_u=0, c_v=0, c_r=0, d_u=1, d_v=1, d_w=1,
                                              d_r=1), "actuator_limits": {"Z": -1.0}})


# -- the law never learns a NaN ------------------------------------------------------------

def test_a_non_finite_law_output_leaves_the_weights_as_they_were():
    ctrl = make_controller(Scenario.defaults().controller)
    ref = Reference(0.0, 0.0, 0.0, 1.0, 0.0, 1.0)
    for k in range(20):
        ctrl.step(nav(t=0.1 * k, z=0.5, u=0.5), ref._replace(t=0.1 * k))
    B = {d: list(B) for d, B in ctrl.weights.items()}
    with pytest.raises(NonFiniteLaw):     # s = inf - inf in yaw, u v r overflow in surge
        ctrl.step(nav(t=2.0, u=1.7e308, v=-1.7e308, r=1e308), ref._replace(t=2.0, r_d=1e308))
    assert {d: list(B) for d, B in ctrl.weights.items()} == B
    out = ctrl.step(nav(t=2.1, z=0.5, u=0.5), ref._replace(t=2.1))
    assert all(map(math.isfinite, out.tau)) and all(math.isfinite(b) for B in ctrl.weights.values() for b in B)


@pytest.mark.parametrize("mode", ["fsmc", "pid"])
def test_a_non_finite_law_output_leaves_the_whole_controller_state_as_it_was(mode):
    """The REMUS's controller (current observer, depth through pitch, fin limits, gain schedule): a step whose
    law is not finite changes nothing of its state: weights, the PID's integral, the per-DOF memory, the
    observer's relative velocity, current and thrust lag, the last wrench."""
    ctrl = Scenario.from_params_file(config_dir() / "remus_survey.yaml",
                                     {"fsmc_controller": {"mode": mode}}).build()[2]
    ref = Reference(0.0, 0.0, 0.0, 3.0, 0.0, 1.5)
    for k in range(20):
        ctrl.step(nav(t=0.1 * k, z=2.5, u=1.2), ref._replace(t=0.1 * k))
    before = ctrl.state
    with pytest.raises(NonFiniteLaw):
        ctrl.step(nav(t=2.0, u=1.7e308, v=-1.7e308, r=1e308), ref._replace(t=2.0, r_d=1e308))
    assert ctrl.state == before and ctrl.observer.current == (before.obs.V_N, before.obs.V_E)
    out = ctrl.step(nav(t=2.1, z=2.5, u=1.2), ref._replace(t=2.1))
    assert all(map(math.isfinite, out.tau)) and ctrl.state.t_last == 2.1


# -- configuration typos ------------------------------------------------------------------

@pytest.mark.parametrize("node,values,message", [
    ("los_guidance", {"lookahed": 3.0}, "unknown parameter 'lookahed' (did you mean 'lookahead'?)"),
    ("fsmc_controller", {"heave.kk": 3.0}, "unknown parameter 'heave.kk' (did you mean 'heave.k'?)"),
    ("plant_sim", {"use_sim_time": "yes"}, "use_sim_time = 'yes' is not allowed"),
    ("los_guidance", {"reference.heading.omgea": 1.0},
     "unknown parameter 'reference.heading.omgea' (did you mean 'reference.heading.omega'?)"),
    ("los_guidance", {"speed_profil": "route"}, "unknown parameter 'speed_profil' (did you mean 'speed_profile'?)"),
    ("fsmc_controller", {"heave.dmax": 30.0}, "unknown parameter 'heave.dmax' (did you mean 'heave.d_max'?)"),
    ("fsmc_controller", {"water.observr": True}, "unknown parameter 'water.observr' (did you mean 'water.observer'?)"),
    ("fsmc_controller", {"gain_sped": 1.5}, "unknown parameter 'gain_sped' (did you mean 'gain_speed'?)"),
    ("los_guidance", {"start_waypont": 2}, "unknown parameter 'start_waypont' (did you mean 'start_waypoint'?)"),
    ("nav_sensors", {"dvl.altitude_mx": 30.0},
     "unknown parameter 'dvl.altitude_mx' (did you mean 'dvl.altitude_max'?)"),
    ("nav_filter", {"twist0_confg": [True] * 15}, "unknown parameter 'twist0_confg' (did you mean 'twist0_config'?)"),
    ("los_guidance", {"arrival_margn": 0.2}, "unknown parameter 'arrival_margn' (did you mean 'arrival_margin'?)"),
])
def test_unknown_names_are_refused_with_the_closest_known(node, values, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        P.validate(P.SCHEMAS[node], values, node)


def test_a_misspelt_section_is_refused(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text("plant_simm:\n  ros__parameters:\n    dt: 0.1\n")
    with pytest.raises(ConfigError, match="section 'plant_simm' is no node of auv_fsmc \\(did you mean 'plant_sim'"):
        Scenario.from_params_file(f)


def test_a_misspelt_vehicle_key_is_refused():
    doc = {"semi_decoupled": dict(m_u=1, m_v=1, m_w=1, m_r=1, c_u=0, c_v=0, c_r=0, d_u=1, d_v=1, d_w=1, d_r=1),
           "damping_quadratc": {"X_uu": -1.0}}
    with pytest.raises(ConfigError, match="unknown key 'damping_quadratc' \\(did you mean 'damping_quadratic'"):
        parse_vehicle(doc)
    doc = {"rigid_body": {"mass": 1.0, "inertia": {"Ixx": 1.0, "Iyy": 1.0, "Izz": 1.0}},
           "damping_quadratic": {"X_uuu": -1.0}}
    with pytest.raises(ConfigError, match="damping_quadratic: unknown key 'X_uuu' \\(did you mean 'X_uu'"):
        parse_vehicle(doc)


@pytest.mark.parametrize("hull,match", [
    ({"lift_slope": 19.0, "x_cp": -0.2, "flow_at": "nose"}, "flow_at = 'nose' must be one of cb, x_cp"),
    ({"lift_slope": 19.0, "x_cp": -0.2, "flow_a": "cb"}, "unknown key 'flow_a' (did you mean 'flow_at'"),
    ({"lift_slope": float("nan"), "x_cp": -0.2, "flow_at": "cb"}, "lift_slope = nan must be a finite number"),
])
def test_a_hostile_hull_lift_is_refused_by_name(hull, match):
    doc = {"rigid_body": {"mass": 1.0, "inertia": {"Ixx": 1.0, "Iyy": 1.0, "Izz": 1.0}}, "hull_lift": hull}
    with pytest.raises(ConfigError, match=re.escape(match)):
        parse_vehicle(doc)


def test_the_shipped_vehicle_files_pass_the_key_check():
    from auv_fsmc.core.vehicle import load_vehicle
    for f in (config_dir() / "vehicles").glob("*.yaml"):
        v = load_vehicle(f)
        assert all(0.0 < m < 1e4 for m in v.tau_max)


@pytest.mark.parametrize("node,name,value", [
    ("plant_sim", "dt", 10.0), ("plant_sim", "disturbance_amplitude", [1e6, 0.0, 0.0, 0.0, 0.0, 0.0]),
    ("los_guidance", "lookahead", 1e-300), ("los_guidance", "ilos_sigma", 1e300),
    ("fsmc_controller", "fuzzy.sigma", 1e-300), ("fsmc_controller", "input_timeout", 1e-9),
    ("los_guidance", "reference.heading.omega", 1e-300), ("los_guidance", "reference.depth.omega", 1e300),
    ("los_guidance", "reference.heading.rate_max", 1e-300), ("los_guidance", "reference.speed.accel_max", 1e300),
    ("los_guidance", "reference.heading.zeta", 0.0), ("los_guidance", "reference.heading.hysteresis", 3.5),
    ("los_guidance", "reference_model", "third"), ("los_guidance", "speed_profile", "fast"),
    ("los_guidance", "speed_profile.decel", 1e-300), ("los_guidance", "speed_profile.min_speed", 1e300),
    ("los_guidance", "speed_profile.excursion", 0.0), ("los_guidance", "outlier.max_speed", 0.0),
    ("los_guidance", "outlier.margin", -1.0), ("los_guidance", "circling_angle", 1.0),
    ("fsmc_controller", "heave.d_max", 1e-300), ("fsmc_controller", "fuzzy.leakage", 1e300),
    ("fsmc_controller", "fuzzy.leakage", -0.1), ("fsmc_controller", "roll.setpoint", 3.0),
    ("fsmc_controller", "pitch.k", float("nan")), ("fsmc_controller", "attitude_control", "yes"),
    ("los_guidance", "reference.speed.rate_max", float("inf")),
    ("los_guidance", "start_waypoint", 0), ("los_guidance", "start_waypoint", 2.5),
    ("fsmc_controller", "water.observer", "yes"), ("fsmc_controller", "water.gain", float("nan")),
    ("fsmc_controller", "water.gain", 0.0), ("fsmc_controller", "water.sway_floor", 1e300),
    ("fsmc_controller", "water.surge", "air"), ("fsmc_controller", "water.min_speed", -1.0),
    ("fsmc_controller", "gain_speed", float("inf")), ("fsmc_controller", "gain_speed", -1.5),
    ("fsmc_controller", "damping_feedforward", "desired"),
    ("los_guidance", "arrival_margin", -0.1), ("los_guidance", "arrival_margin", float("nan")),
    ("plant_sim", "odometry_output", "filtered"),
    ("nav_sensors", "dvl.rate", -1.0), ("nav_sensors", "imu.rate", float("nan")), ("nav_sensors", "gps.sigma", 1e300),
    ("nav_sensors", "imu.orientation_sigma", [0.1, 0.1]), ("nav_sensors", "imu.orientation_bias_tau", 0.0),
    ("nav_sensors", "dvl.tilt_max", 2.0), ("nav_sensors", "seabed_depth", 0.0), ("nav_sensors", "enabled", "yes"),
    ("nav_sensors", "usbl.range_fraction", float("inf")),
    ("nav_filter", "imu0_config", [True] * 14), ("nav_filter", "imu0_config", [1.0] * 15),
    ("nav_filter", "twist0_rejection_threshold", 0.0), ("nav_filter", "pose1_rejection_threshold", float("nan")),
    ("nav_filter", "process_noise_covariance", [-1.0] + [0.01] * 14),
    ("nav_filter", "initial_estimate_covariance", [float("nan")] * 15), ("nav_filter", "initial_state", [0.0] * 3),
    ("nav_filter", "time_mode", "fast"), ("nav_filter", "frequency", 0.0),
    ("nav_filter", "initial_state", [1e300] * 15), ("nav_filter", "process_noise_covariance", [1e300] * 15),
    ("nav_filter", "initial_estimate_covariance", [1e7] * 15), ("nav_sensors", "usbl.transceiver_ned", [1e300, 0, 0]),
])
def test_meaningless_values_are_refused_by_range(node, name, value):
    with pytest.raises(ConfigError, match=f"parameter {name} = .* is not allowed"):
        P.validate(P.SCHEMAS[node], {name: value}, node)


def test_a_huge_gain_with_a_huge_limit_flies_finite():
    """yaw.k 1e5 with tau_max 1e6: the command is absurd, the vehicle's actuators are not."""
    sc = Scenario.from_params_file(None, {"fsmc_controller": {"yaw.k": 1e5, "yaw.tau_max": 1e6},
                                          "plant_sim": {"t_max": 200.0}})
    objs = sc.build()
    res = simulate(sc, objects=objs)
    assert np.all(np.isfinite(res.nav)) and objs[0].clipped > 0


@settings(max_examples=40, deadline=None)
@given(omega=st.floats(0.01, 10.0), rate=st.floats(1e-3, 100.0), acc=st.floats(1e-3, 100.0),
       decel=st.floats(1e-3, 10.0), dt=st.sampled_from([0.01, 0.1, 1.0]))
def test_any_allowed_reference_and_profile_keeps_the_guidance_finite_and_within_its_limits(omega, rate, acc, decel,
                                                                                        dt):
    """The guidance fed a vehicle that wanders (random walk) with the extremes of every range."""
    over = {f"reference.{d}.{f}": v for d in ("heading", "depth", "speed")
            for f, v in (("omega", omega), ("rate_max", rate), ("accel_max", acc))}
    sc = Scenario.from_params_file(None, {"los_guidance": {**over, "speed_profile.decel": decel}})
    from auv_fsmc.core.scenario import make_guidance
    g = make_guidance(sc.guidance)
    rng = np.random.default_rng(0)
    p = np.zeros(3)
    for k in range(200):
        p = p + rng.normal(0.0, 0.3, 3) * dt
        ref = g.update(nav(t=k * dt, x=p[0], y=p[1], z=p[2], psi=float(rng.uniform(-3, 3)), u=float(rng.normal()),
                           v=float(rng.normal(0, 0.2)), w=float(rng.normal(0, 0.2)), r=float(rng.normal(0, 0.2))))
        vals = ref[1:11]
        assert all(map(math.isfinite, vals)), ref
        assert abs(ref.r_d) <= rate + 1e-9 and abs(ref.z_dot_d) <= rate + 1e-9 and abs(ref.u_dot_d) <= rate + 1e-9
        assert abs(ref.r_dot_d) <= acc * (1 + 1e-9) and abs(ref.z_ddot_d) <= acc * (1 + 1e-9)


def test_an_arrival_margin_at_or_beyond_the_sphere_is_refused_naming_both():
    with pytest.raises(ConfigError, match=r"arrival_margin = 1 is not allowed with acceptance_radius = 1"):
        Scenario.from_params_file(None, {"los_guidance": {"arrival_margin": 1.0}}).build()


def test_navigation_without_a_truth_only_plant_is_refused_naming_both():
    with pytest.raises(ConfigError, match=r"nav_sensors.enabled = true is not allowed with "
                                          r"plant_sim.odometry_output = 'odom'"):
        Scenario.from_params_file(None, {"nav_sensors": {"enabled": True}})
