"""The mission judged on the true track (core/mission_judge.py, core/metrics.py's truth beside the
odometry): figures by hand, blocks against the whole, a measured track that enters a sphere the
true one misses, agreement with the guidance's own bookkeeping when the odometry is the truth,
and the path error that judges a dense route."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_fsmc.core.failures import failure_reasons
from auv_fsmc.core.guidance import Reference
from auv_fsmc.core.metrics import MetricsAccumulator, run_metrics
from auv_fsmc.core.mission_judge import TrackJudge, route_of_params
from auv_fsmc.core.nav import NavState
from auv_fsmc.core.paths import config_dir
from auv_fsmc.core.runlog import RunLog
from auv_fsmc.core.scenario import Scenario
from auv_fsmc.core.simulator import simulate

ROUTE = (np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 10.0, 0.0]]), 1.0)


def _nav(t, p, nu=(0.0,) * 6):
    return np.array([t, *p, 0.0, 0.0, 0.0, *nu])


def test_sphere_margins_path_error_and_energy_by_hand():
    # four steps towards waypoint 1 at 0.6 m beside the leg, then two on the next leg
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    p = np.array([[2.0, 0.6, 0.0], [6.0, 0.6, 0.0], [9.0, 0.6, 0.0], [9.6, 0.6, 0.0], [9.9, 2.0, 0.0],
                  [9.9, 6.0, 0.0]])
    target = np.array([1, 1, 1, 2, 2, 2])          # the guidance switched at t = 3 (its odometry was inside)
    nu = np.zeros((6, 6))
    nu[:, 0], nu[:, 5] = 2.0, 0.1
    tau = np.zeros((6, 6))
    tau[:, 0], tau[:, 5] = 10.0, -5.0               # |10 * 2| + |-5 * 0.1| = 20.5 W
    j = TrackJudge(*ROUTE)
    j.add(t, p, nu, tau, target, np.ones(6, bool))
    r = j.result()
    d1 = [math.hypot(x - 10.0, y) for x, y, _ in p]
    # waypoint 1: approached over t = 0-2, and after the switch while the distance shrinks (t = 3 only)
    assert r["spheres"][0]["closest"] == pytest.approx(min(d1[:4]))
    assert r["spheres"][0]["margin"] == pytest.approx(1.0 - math.hypot(0.4, 0.6))
    assert r["spheres"][0]["entered"] and r["spheres"][0]["passed"]
    # waypoint 2: approached, not passed, not entered: not (yet) a miss
    assert r["spheres"][1]["closest"] == pytest.approx(math.hypot(0.1, 4.0))
    assert not r["spheres"][1]["entered"] and not r["spheres"][1]["passed"] and r["misses"] == []
    # the distance from the leg's segment: 0.6 m on leg 1; on leg 2 (x = 10) 0.1 m and 0.1 m; at t = 3 0.4 m
    e = np.array([0.6, 0.6, 0.6, 0.4, 0.1, 0.1])
    assert r["path_error_rms"] == pytest.approx(math.sqrt(np.mean(e ** 2)))
    assert r["path_error_max"] == pytest.approx(0.6)
    # 20.5 W held over five intervals and the last step over the interval before it: 6 s
    assert r["energy"] == pytest.approx(20.5 * 6.0)
    dist = np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))
    assert r["distance"] == pytest.approx(dist)
    assert r["energy_per_km"] == pytest.approx(20.5 * 6.0 / (dist / 1000.0))


def test_the_energy_holds_each_command_over_its_interval_and_the_legs_keep_their_own_path_error():
    """Uneven intervals and a power that changes every step: energy = sum_k P_k (t_{k+1} - t_k), the last step
    held over the interval before it (the command held, not the next one's); the path error per leg by hand."""
    t = np.array([0.0, 0.5, 2.0, 2.5, 4.5])
    p = np.array([[2.0, 0.3, 0.0], [5.0, -0.4, 0.0], [9.6, 0.2, 0.0], [10.5, 3.0, 0.0], [10.2, 7.0, 0.0]])
    target = np.array([1, 1, 1, 2, 2])
    nu, tau = np.zeros((5, 6)), np.zeros((5, 6))
    nu[:, 0], nu[:, 2] = [1.0, 1.5, 2.0, 1.0, 0.5], [0.1, -0.2, 0.0, 0.3, 0.1]
    tau[:, 0], tau[:, 2] = [4.0, -6.0, 8.0, 2.0, 10.0], [20.0, 10.0, -5.0, 1.0, 0.0]
    j = TrackJudge(*ROUTE)
    j.add(t, p, nu, tau, target, np.ones(5, bool))
    r = j.result()
    power = [abs(a * b) + abs(c * d) for a, b, c, d in zip(tau[:, 0], nu[:, 0], tau[:, 2], nu[:, 2])]
    energy = sum(power[k] * (t[k + 1] - t[k]) for k in range(4)) + power[4] * (t[4] - t[3])
    assert r["energy"] == pytest.approx(energy, rel=1e-12)
    e1, e2 = [0.3, 0.4, 0.2], [0.5, 0.2]          # |y| on leg 1 (y = 0), |x - 10| on leg 2 (x = 10)
    assert j.path_error_rms_over([1]) == pytest.approx(math.sqrt(np.mean(np.square(e1))), rel=1e-12)
    assert j.path_error_rms_over([2]) == pytest.approx(math.sqrt(np.mean(np.square(e2))), rel=1e-12)
    assert r["path_error_rms"] == pytest.approx(math.sqrt(np.mean(np.square(e1 + e2))), rel=1e-12)


def test_a_waypoint_passed_outside_its_sphere_is_missed_by_its_closest_approach():
    t = np.arange(5.0)
    p = np.array([[8.0, 1.5, 0.0], [9.5, 1.5, 0.0], [10.5, 1.5, 0.0], [10.5, 3.0, 0.0], [10.5, 5.0, 0.0]])
    j = TrackJudge(*ROUTE)
    j.add(t, p, np.zeros((5, 6)), np.zeros((5, 6)), [1, 1, 2, 2, 2], np.ones(5, bool))
    r = j.result()
    assert r["misses"] == [(1, pytest.approx(math.hypot(0.5, 1.5)))]
    assert r["sphere_margin_min"] == pytest.approx(1.0 - math.hypot(0.5, 1.5))


def _series(seed, n):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.05, 0.3, n))
    x = np.cumsum(rng.uniform(0.0, 0.3, n))
    p = np.stack([x, rng.normal(scale=0.5, size=n), rng.normal(scale=0.2, size=n)], axis=1)
    nav = np.zeros((n, 13))
    nav[:, 0], nav[:, 1:4], nav[:, 7:13] = t, p, rng.normal(size=(n, 6))
    truth = nav.copy()
    truth[:, 1:4] += rng.normal(scale=0.1, size=(n, 3))
    truth[:, [6, 7]] += rng.normal(scale=0.05, size=(n, 2))
    target = np.minimum(1 + (x > 10.0) + (x > 20.0), 2)
    return (t, rng.normal(size=(n, 3)), rng.normal(scale=50, size=(n, 3)), rng.random((n, 3)) > 0.7,
            rng.normal(size=n), nav, truth, rng.normal(scale=20, size=(n, 6)), target)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.integers(2, 300), cuts=st.lists(st.integers(1, 299), max_size=6))
def test_the_judged_metrics_in_blocks_equal_those_of_the_whole(seed, n, cuts):
    t, e, tau, sat, ct, nav, truth, wrench, target = _series(seed, n)
    att = truth[:, [4, 5, 3]]
    whole = run_metrics(t, e, tau, sat, ct, [], True, 5.0, target=target, att=att, nav=nav, truth=truth,
                        wrench=wrench, route=ROUTE)
    acc = MetricsAccumulator(5.0, route=ROUTE)
    done = np.arange(n) == n - 1
    edges = [0] + sorted({c for c in cuts if c < n}) + [n]
    for a, b in zip(edges[:-1], edges[1:]):
        acc.add(t[a:b], e[a:b], tau[a:b], sat[a:b], ct[a:b], att[a:b], target[a:b], done[a:b], nav[a:b],
                truth[a:b], wrench[a:b])
    parts = acc.result([], True)
    for k in ("sphere_margin_min", "path_error_rms", "path_error_max", "energy", "distance", "energy_per_km"):
        assert parts[k] == pytest.approx(whole[k], rel=1e-12, abs=1e-12, nan_ok=True), k
    assert parts["spheres"] == whole["spheres"]
    for dof in ("surge", "heave", "yaw"):
        for k, v in whole[dof].items():
            assert parts[dof][k] == pytest.approx(v, rel=1e-12, abs=1e-12, nan_ok=True), (dof, k)
            assert parts["measured"][dof][k] == pytest.approx(whole["measured"][dof][k], rel=1e-12, abs=1e-12,
                                                              nan_ok=True)


def test_the_errors_judged_on_the_truth_are_the_reference_against_the_true_state():
    t, e, tau, sat, ct, nav, truth, wrench, target = _series(5, 200)
    m = run_metrics(t, e, tau, sat, ct, [], True, 0.0, nav=nav, truth=truth, wrench=wrench, route=ROUTE)
    plain = run_metrics(t, e, tau, sat, ct, [], True, 0.0)
    e_true = e + (truth - nav)[:, [7, 3, 6]]
    assert m["judged_on"] == "true state" and plain["judged_on"] == "odometry"
    assert m["heave"]["rms"] == pytest.approx(np.sqrt(np.mean(e_true[:-1, 1] ** 2)))
    assert m["measured"]["heave"]["rms"] == pytest.approx(plain["heave"]["rms"])
    assert m["surge"]["effort_int_tau2"] == plain["surge"]["effort_int_tau2"]     # the same commands


def test_a_measured_track_inside_a_sphere_the_true_track_misses_is_a_failure():
    t = np.arange(12.0)
    x = np.linspace(0.0, 11.0, 12)
    nav = np.zeros((12, 13))
    nav[:, 0], nav[:, 1], nav[:, 2], nav[:, 7] = t, x, 0.9, 1.0      # odometry 0.9 m beside waypoint 1
    truth = nav.copy()
    truth[:, 2] = 1.1                                                 # the vehicle 1.1 m beside it
    target = np.where(x < 10.0, 1, 2)                                 # the guidance reached it on its odometry
    args = (t, np.zeros((12, 3)), np.zeros((12, 3)), np.zeros((12, 3)), np.zeros(12), [(10.0, 1)], False, 0.0)
    kw = dict(target=target, nav=nav, wrench=np.zeros((12, 6)), route=ROUTE)
    measured = run_metrics(*args, **kw)
    judged = run_metrics(*args, truth=truth, **kw)
    assert "missed_waypoint" not in failure_reasons(measured)
    assert judged["waypoint_misses"] == [{"waypoint": 1, "distance": pytest.approx(1.1)}]
    assert "missed_waypoint" in failure_reasons(judged)
    assert judged["measured"]["waypoint_misses"] == []       # what the odometry said, beside it
    assert judged["waypoint_arrivals"] == [] and [a["waypoint"] for a in judged["measured"]["waypoint_arrivals"]] == [1]


def test_noisy_odometry_runs_are_judged_on_the_true_state():
    """Paper runs with 0.15 m odometry noise: wherever the true track never came within R of a waypoint
    from the step the guidance first approached it to the end (a window the judge's own lies inside), the
    run fails on it, whatever the guidance counted on its odometry; and at least one such run is among the
    seeds."""
    wps, R = route_of_params(Scenario.from_params_file().guidance)
    found = 0
    for seed in range(1, 9):
        res = simulate(Scenario.from_params_file(None, {"plant_sim": {"noise_position": 0.15, "seed": seed}}))
        m = res.metrics()
        assert m["judged_on"] == "true state"
        d = np.linalg.norm(res.nav_true[:, None, 1:4] - wps[None, :], axis=2)
        never = {k for k in range(1, len(wps)) if np.min(d[res.ref[:, 9] >= k, k], initial=np.inf) > R}
        assert never <= {x["waypoint"] for x in m["waypoint_misses"]}
        if never and not res.misses:
            found += 1
            assert "missed_waypoint" in failure_reasons(m) and m["measured"]["waypoint_misses"] == []
    assert found


@pytest.mark.parametrize("params, mode", [("paper.yaml", "fsmc"), ("paper.yaml", "smc_sign"),
                                          ("route_checks.yaml", "fsmc"), ("dense_route.yaml", "smc_sign"),
                                          ("dense_route.yaml", "pid")])
def test_on_exact_odometry_the_judge_agrees_with_the_guidance(params, mode):
    """Without noise the odometry is the truth: the judge, fed it, passes and misses what the guidance's
    own bookkeeping (eq. 7 and the plane rule) passed and missed."""
    sc = Scenario.from_params_file(config_dir() / params, {"fsmc_controller": {"mode": mode}})
    res = simulate(sc)
    j = TrackJudge(*res.route)
    live = np.ones(len(res.t), bool)
    live[-1] = not res.complete
    done = ~live if res.complete else None
    j.add(res.t, res.nav[:, 1:4], res.nav[:, 7:13], res.tau, res.ref[:, 9], live, done)
    r = j.result()
    assert [k for k, _ in r["misses"]] == [k for k, _ in res.misses]
    reached = {k for _, k in res.arrivals}
    assert {s["waypoint"] for s in r["spheres"] if s["entered"]} >= reached


def test_the_path_error_judges_a_dense_route_where_no_leg_has_a_steady_sample():
    """22 legs of 4 m: no steady sample, so the per-DOF bounds judge nothing and those legs are judged on
    the distance from the path; FSMC stays within the sphere's radius of it, the chattering SMC-sign does
    not."""
    runs = {mode: simulate(Scenario.from_params_file(config_dir() / "dense_route.yaml",
                                                     {"fsmc_controller": {"mode": mode}})).metrics()
            for mode in ("fsmc", "smc_sign")}
    for m in runs.values():
        assert m["steady_steps"] == 0 and len(m["short_legs"]) >= 15
    assert failure_reasons(runs["fsmc"]) == [] and runs["fsmc"]["path_error_rms_short_legs"] < 1.0
    assert "tracking_path" in failure_reasons(runs["smc_sign"])
    assert runs["smc_sign"]["path_error_rms_short_legs"] > 1.0
    assert runs["smc_sign"]["yaw"]["total_variation"] > 50 * runs["fsmc"]["yaw"]["total_variation"]


def _feed(log, res, truth=True, skip=(), hostile=()):
    for k in range(len(res.t)):
        key = int(round(res.t[k] * 1e9))
        if k in hostile:
            log.add_truth(key, NavState(*([math.nan] * 13)))
        elif truth and k not in skip:
            log.add_truth(key, NavState(*res.nav_true[k]))
        log.add_nav(key, NavState(*res.nav[k]))
        r = res.ref[k]
        log.add_ref(key, Reference(res.t[k], *r[[0, 1, 2, 3, 4, 5, 6]]))
        log.add_accel(key, tuple(r[10:13]))
        tgt = r[9]
        reached = sum(1 for ta, _ in res.arrivals if ta <= res.t[k] + 1e-9)
        complete = res.complete and k == len(res.t) - 1
        log.add_status(key, (tgt + 1.0, r[7], r[8], float(complete), reached, 0, 0.0, 0, 0, 0.0, 0.0, 0.0, 0.0))
        log.add_tau(key, tuple(res.tau[k]))
        st = [v for i in range(3) for v in (res.error[k, i], res.s[k, i], res.d_hat[k, i], *res.B[k, i],
                                            float(res.saturated[k, i]), res.tau[k, (0, 2, 5)[i]])]
        log.add_state(key, st)


def test_a_run_log_with_the_truth_is_judged_as_the_core_judges_the_run():
    res = simulate(Scenario.from_params_file(None, {"plant_sim": {"noise_position": 0.1, "noise_angle": 0.01,
                                                                  "seed": 4}}))
    log = RunLog(accelerations=True)
    log.set_route(*res.route)
    _feed(log, res, skip={7}, hostile={9})
    m = log.metrics()
    # step 7's truth lost, step 9's not a state (NaN: rejected): those steps take their odometry, nothing NaN
    assert m["judged_on"] == "true state" and m["truth_missing"] == 2 and m["truth_rejected"] == 1
    assert m["non_finite_steps"] == 0
    res.nav_true = res.nav_true.copy()
    res.nav_true[[7, 9]] = res.nav[[7, 9]]          # what the log judged those two steps on
    core = res.metrics()
    for k in ("sphere_margin_min", "path_error_rms", "energy", "distance"):
        assert m[k] == pytest.approx(core[k], rel=1e-9), k
    assert m["heave"]["rms_steady"] == pytest.approx(core["heave"]["rms_steady"], rel=1e-9)
    assert m["measured"]["heave"]["rms_steady"] == pytest.approx(core["measured"]["heave"]["rms_steady"], rel=1e-9)
    plain = RunLog(accelerations=True)
    plain.set_route(*res.route)
    _feed(plain, res, truth=False)
    assert plain.metrics()["judged_on"] == "odometry"


def test_long_legs_are_judged_by_their_steady_figures_not_by_the_corners_cut():
    """The paper's route: every leg after the start-up has steady samples, so the path error (the corners
    the guidance cuts on purpose are in it) is a figure, not a verdict; on the legs' second halves, away
    from the corners, FSMC is within centimetres of the path."""
    res = simulate(Scenario.from_params_file())
    m = res.metrics()
    assert m["short_legs"] == [] and math.isnan(m["path_error_rms_short_legs"])
    assert m["path_error_max"] > 1.0 and failure_reasons(m) == []
    wps, _ = res.route
    k = res.ref[:, 9].astype(int)
    a, b = wps[k - 1], wps[k]
    s = np.einsum("ij,ij->i", res.nav[:, 1:4] - a, b - a) / np.einsum("ij,ij->i", b - a, b - a)
    far = (s > 0.5) & (s < 1.0) & (res.t > 20.0)
    e = np.linalg.norm(res.nav[:, 1:4] - (a + s[:, None] * (b - a)), axis=1)
    assert far.sum() > 500 and e[far].max() < 0.05
