"""The core closed loop on the paper's route (section V)."""
import math

import numpy as np
import pytest

from auv_fsmc.core.paths import config_dir
from auv_fsmc.core.scenario import Scenario
from auv_fsmc.core.simulator import simulate


def run(params="paper.yaml", **over):
    sc = Scenario.from_params_file(config_dir() / params, over)
    return simulate(sc)


@pytest.fixture(scope="module")
def certain():
    return run()


def test_the_route_is_completed_in_order(certain):
    assert certain.complete
    assert [k for _, k in certain.arrivals] == [1, 2, 3, 4, 5]
    t = [ta for ta, _ in certain.arrivals]
    assert t == sorted(t)
    # ~161 m of route at 1 m/s plus the turn-around at (100, 0): well under the 400 s limit
    assert 150.0 < certain.t[-1] < 200.0


def test_tracking_bounds_without_disturbance(certain):
    m = certain.metrics()
    assert m["heave"]["rms_after_transient"] < 0.05      # m: the depth profile is followed
    assert m["surge"]["rms_after_transient"] < 0.05      # m/s
    assert m["cross_track_rms"] < 1.0                     # m, dominated by the turn-around
    assert m["yaw"]["time_saturated"] == 0.0


@pytest.mark.parametrize("mode", ["smc_sign", "smc_tanh", "fsmc"])
def test_uncertain_model_with_disturbances_completes(mode):
    res = run("paper_disturbed.yaml", fsmc_controller={"mode": mode})
    assert res.complete and [k for _, k in res.arrivals] == [1, 2, 3, 4, 5]


def test_sign_chatters_and_fsmc_tracks_depth_better_than_tanh():
    m = {mode: run("paper_disturbed.yaml", fsmc_controller={"mode": mode}).metrics()
         for mode in ("smc_sign", "smc_tanh", "fsmc")}
    assert m["smc_sign"]["heave"]["total_variation"] > 20 * m["smc_tanh"]["heave"]["total_variation"]
    assert m["fsmc"]["heave"]["rms_after_transient"] < m["smc_tanh"]["heave"]["rms_after_transient"]


def test_runs_are_deterministic_with_noise_and_a_gauss_markov_current():
    over = {"plant_sim": {"noise_position": 0.05, "noise_angle": 0.01, "current_ned": [0.1, 0.1, 0.0],
                          "current_mu": 0.05, "current_sigma": 0.05, "seed": 3}}
    a = run(**over)
    b = run(**over)
    np.testing.assert_array_equal(a.nav, b.nav)
    np.testing.assert_array_equal(a.tau, b.tau)
    c = run(plant_sim=dict(over["plant_sim"], seed=4))
    assert not np.array_equal(a.nav[:50], c.nav[:50])


def _good_6dof_tracking(res, sc, effort_share=0.5, yaw_estimate_max=5.0):
    """What good tracking on the 6-DOF paper vehicle is: every waypoint inside its sphere in
    order, no circling, |roll|, |pitch| <= 0.35 rad, never more than 0.3 m above the surface,
    depth within 10 % of the sphere's radius and heading within 0.05 rad after the transient,
    no saturation and under `effort_share` of every actuator limit, the fuzzy estimate below 50 N in
    heave (twice the disturbance plus model error the gains are designed for, 15-25 N) and
    `yaw_estimate_max` N m in yaw."""
    n_wp = len(sc.guidance["waypoints"]) // 3
    m = res.metrics()
    assert res.outcome == "complete" and [i for _, i in res.arrivals] == list(range(1, n_wp)) and not res.circling
    assert m["waypoint_misses"] == [] and m["sphere_margin_min"] >= 0.0
    nav = res.nav_true
    assert np.abs(nav[:, 4]).max() <= 0.35 and np.abs(nav[:, 5]).max() <= 0.35
    assert nav[:, 3].min() >= -0.3
    assert m["heave"]["rms_after_transient"] <= 0.1 * sc.guidance["acceptance_radius"]
    assert m["yaw"]["rms_after_transient"] <= 0.05 and m["surge"]["rms_after_transient"] <= 0.1
    assert not res.saturated.any()
    lim = np.array([sc.controller[f"{d}.tau_max"] for d in ("surge", "heave", "yaw")])
    assert (np.abs(res.tau[:, [0, 2, 5]]).max(axis=0) < effort_share * lim).all()
    assert np.abs(res.d_hat[:, 1]).max() < 50.0 and np.abs(res.d_hat[:, 2]).max() < yaw_estimate_max


@pytest.mark.parametrize("params", ["paper.yaml", "paper_disturbed.yaml"])
@pytest.mark.parametrize("mode", ["smc_tanh", "fsmc"])
def test_fossen6dof_plant_flies_the_route_well(params, mode):
    """With the reference model (the default) the 6-DOF paper vehicle flies the paper's route
    well by every measure above, certain and disturbed, SMC-tanh and FSMC."""
    sc = Scenario.from_params_file(config_dir() / params, {"plant_sim": {"model": "fossen6dof"},
                                                          "fsmc_controller": {"mode": mode}})
    _good_6dof_tracking(simulate(sc), sc)


@pytest.mark.xfail(strict=True, reason="the paper's raw LOS at cruise speed asks for 2 m of depth within 2 m of "
                   "track on the first leg: the 6-DOF vehicle misses that waypoint by 1.3 m (SMC-tanh and FSMC alike; "
                   "its pitch stays within 0.35 rad now); the reference model and speed profile fly it (tests above); "
                   "strict, so a change shows up as a failure of this marker")
def test_fossen6dof_with_the_papers_raw_los_flies_the_route_well():
    sc = Scenario.from_params_file(config_dir() / "paper_disturbed.yaml", {
        "plant_sim": {"model": "fossen6dof"}, "los_guidance": {"reference_model": "none", "speed_profile": "cruise"}})
    _good_6dof_tracking(simulate(sc), sc)


MISMATCH = {"over": {"inertia": 1.3, "coriolis": 1.3, "damping": 0.7},
            "under": {"inertia": 0.7, "coriolis": 0.7, "damping": 1.3}}
CURRENT_6DOF = config_dir() / "paper_6dof_current.yaml"     # 0.5 m/s from 45 degrees, from rest


def six_dof_in_current(way, observer=True, towards_deg=45.0, guidance=None):
    """The paper's route on the 6-DOF vehicle from rest in 0.5 m/s towards `towards_deg` (from north),
    the law's estimates 30 % off `way`, with the water-relative observer on or off (and los_guidance
    overrides `guidance`)."""
    es = {f"estimate_scale.{k}": v for k, v in MISMATCH[way].items()}
    c = math.radians(towards_deg)
    sc = Scenario.from_params_file(CURRENT_6DOF, {
        "plant_sim": {"current_ned": [0.5 * math.cos(c), 0.5 * math.sin(c), 0.0]},
        "los_guidance": dict(guidance or {}), "fsmc_controller": {**es, "water.observer": observer}})
    return sc, simulate(sc)


def assert_good_flight_in_current(sc, r):
    """Good tracking as above (_good_6dof_tracking), with what the current costs: surge pushes through 0.5 m/s
    with up to 80 % of its limit (206-218 N of 300 measured), and the yaw estimate takes the current's
    unmodelled moment within half its bound d_max = 60 N m (23 N m measured; the law on the velocity over
    ground pinned it at 59.97)."""
    _good_6dof_tracking(r, sc, effort_share=0.8, yaw_estimate_max=30.0)


@pytest.mark.parametrize("way,towards_deg", [("over", 45.0), ("under", 45.0), ("over", 30.0), ("under", 120.0)])
def test_fossen6dof_from_rest_in_a_half_metre_current_reaches_every_waypoint(way, towards_deg):
    """The paper's 6-DOF route from rest in 0.5 m/s (config/paper_6dof_current.yaml: the water-relative law, ILOS
    and a heading reference that can take the crab in the first 2 m), 30 % mismatch either way: every sphere.
    30 degrees is where ILOS with sigma = 0.3 (underdamped) overshot leg 2's sphere by 0.17 m; 45 degrees is
    where the default heading reference (0.2 rad/s, 0.1 rad/s^2) was set 1.3 m off waypoint 1."""
    sc, r = six_dof_in_current(way, True, towards_deg)
    assert_good_flight_in_current(sc, r)


def test_fossen6dof_in_a_half_metre_current_misses_without_the_water_relative_law():
    """The same flight with c_hat on the velocity over ground (the Munk term c_r u v is then wrong by c_r U V_c):
    the over-estimated law tracks yaw ten times worse and misses waypoint 2."""
    _, r = six_dof_in_current("over", True)
    _, ground = six_dof_in_current("over", False)
    assert ground.metrics()["yaw"]["rms_after_transient"] > 10 * r.metrics()["yaw"]["rms_after_transient"]
    assert [i for i, _ in ground.misses] == [2]


@pytest.mark.parametrize("heading", [{}, {"reference.heading.rate_max": 0.2, "reference.heading.accel_max": 0.1}])
def test_the_slow_heading_reference_or_an_underdamped_ilos_loses_a_sphere_in_the_current(heading):
    """Why the file's guidance settings (a test that fails if either is not what makes the difference): the
    default heading reference misses waypoint 1 at 45 degrees; ILOS sigma = 0.3 misses waypoint 2 at 30."""
    towards, sigma = (45.0, 0.2) if heading else (30.0, 0.3)
    _, r = six_dof_in_current("over", True, towards, {"ilos_sigma": sigma, **heading})
    assert [i for i, _ in r.misses] == ([1] if heading else [2])
