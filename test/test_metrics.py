"""The metrics and the failure definition against hand computations on small synthetic logs."""
import math

import numpy as np
import pytest

from auv_fsmc.core.failures import REASONS, FailureCriteria, failure_reasons, succeeded
from auv_fsmc.core.metrics import MetricsAccumulator, run_metrics


def _cols(surge, heave=None, yaw=None):
    n = len(surge)
    z = [0.0] * n
    return np.array([surge, heave or z, yaw or z], dtype=float).T


def test_the_terminal_sample_enters_no_figure():
    """t = 0..3 s; the last step is the 'complete' one (u_d = 0: an error of 1 m/s, a command of 5 N)
    whose command the plant never applies."""
    t = [0.0, 1.0, 2.0, 3.0]
    e, tau, sat = _cols([0.1, 0.1, 0.1, 1.0]), _cols([1.0, 1.0, 1.0, 5.0]), _cols([0, 0, 0, 1])
    done = run_metrics(t, e, tau, sat, [0.0] * 4, [], True)["surge"]
    assert done["rms"] == pytest.approx(0.1) and done["max_abs"] == pytest.approx(0.1)
    assert done["iae"] == pytest.approx(0.3) and done["effort_int_tau2"] == pytest.approx(3.0)
    assert done["total_variation"] == 0.0 and done["time_saturated"] == 0.0 and done["max_abs_tau"] == 1.0
    # the same log of a run that did not finish: its last sample is an ordinary one, held 1 s
    open_ = run_metrics(t, e, tau, sat, [0.0] * 4, [], False)["surge"]
    assert open_["rms"] == pytest.approx(math.sqrt((3 * 0.01 + 1.0) / 4)) and open_["max_abs"] == 1.0
    assert open_["effort_int_tau2"] == pytest.approx(3.0 + 25.0) and open_["total_variation"] == pytest.approx(4.0)
    assert open_["time_saturated"] == pytest.approx(1.0) and open_["max_abs_tau"] == 5.0


def test_the_settling_window_after_each_waypoint_switch_and_per_leg_rms():
    """t = 0..9 s, switches at 3 s (to waypoint 1) and 8 s (to 2); transient 1 s, settle 2 s:
    steady samples at 1, 2 (leg of waypoint 0) and 5, 6, 7 (waypoint 1); error = t."""
    t = np.arange(10.0)
    target = [0, 0, 0, 1, 1, 1, 1, 1, 2, 2]
    m = run_metrics(t, _cols(list(t)), _cols([0.0] * 10), _cols([0] * 10), np.zeros(10), [], False,
                    t_transient=1.0, target=target, t_settle=2.0)
    assert m["steady_steps"] == 5
    assert m["surge"]["rms_steady"] == pytest.approx(math.sqrt((1 + 4 + 25 + 36 + 49) / 5))
    assert m["surge"]["max_abs_steady"] == 7.0
    assert m["surge"]["rms_after_transient"] == pytest.approx(math.sqrt(sum(k * k for k in range(1, 10)) / 9))
    assert [(g["waypoint"], g["steps"]) for g in m["legs"]] == [(0, 2), (1, 3)]
    assert m["legs"][0]["surge"] == pytest.approx(math.sqrt(2.5))
    assert m["legs"][1]["surge"] == pytest.approx(math.sqrt((25 + 36 + 49) / 3))
    assert m["heave"]["rms_steady"] == 0.0


def test_effort_and_total_variation_whole_run_and_after_the_transient():
    """tau = 3, 1, 2, 2, 0 at t = 0..4 s, transient 2 s: whole 9 + 1 + 4 + 4 + 0 (the last held
    1 s), after 4 + 4 + 0; TV whole 2 + 1 + 0 + 2, after (2 -> 2, 2 -> 0) 2."""
    t = np.arange(5.0)
    m = run_metrics(t, _cols([0.0] * 5), _cols([3.0, 1.0, 2.0, 2.0, 0.0]), _cols([0] * 5), np.zeros(5), [], False,
                    t_transient=2.0)["surge"]
    assert m["effort_int_tau2"] == pytest.approx(18.0) and m["effort_after_transient"] == pytest.approx(8.0)
    assert m["total_variation"] == pytest.approx(5.0) and m["total_variation_after_transient"] == pytest.approx(2.0)


def test_time_and_share_in_saturation():
    """t = 0, 1, 2, 4 s (holds 1, 1, 2 and the last 2 s: 6 s): surge saturated at 1 and 2 s (1 + 2 s),
    heave at 4 s (2 s)."""
    t = [0.0, 1.0, 2.0, 4.0]
    sat = _cols([0, 1, 1, 0], [0, 0, 0, 1])
    m = run_metrics(t, _cols([0.0] * 4), _cols([0.0] * 4), sat, np.zeros(4), [], False)
    assert m["surge"]["time_saturated"] == pytest.approx(3.0) and m["surge"]["saturated_share"] == pytest.approx(3 / 6)
    assert m["heave"]["saturated_share"] == pytest.approx(2 / 6)
    assert m["saturated_share_any"] == pytest.approx(5 / 6)


def test_a_non_finite_step_is_counted_and_enters_no_sum():
    t = [0.0, 1.0, 2.0]
    m = run_metrics(t, _cols([1.0, math.nan, 3.0]), _cols([1.0, 2.0, math.inf]), _cols([0] * 3), np.zeros(3), [],
                    False)
    assert m["non_finite_steps"] == 2
    assert m["surge"]["rms"] == pytest.approx(1.0) and m["surge"]["effort_int_tau2"] == pytest.approx(1.0)
    assert "non_finite" in failure_reasons(m)


def test_arrivals_and_misses_per_waypoint():
    acc = MetricsAccumulator(0.0)
    acc.add([0.0, 1.0], _cols([0.0, 0.0]), _cols([0.0, 0.0]), _cols([0, 0]), [0.0, 0.0])
    m = acc.result([(0.5, 1), (0.9, 3)], True, misses=[(2, 1.7)], arrival_distances=[(1, 0.93)])
    assert m["waypoint_arrivals"][0] == {"waypoint": 1, "t": 0.5, "distance": 0.93}
    assert math.isnan(m["waypoint_arrivals"][1]["distance"])       # not known: not made up
    assert m["waypoint_misses"] == [{"waypoint": 2, "distance": 1.7}]
    assert m["outcome"] == "complete_with_misses"


def _good():
    """A clean run's metrics: every bound met."""
    t = np.arange(0.0, 60.0, 0.5)
    e = _cols([0.01] * t.size, [0.02] * t.size, [0.01] * t.size)
    nav = np.zeros((t.size, 13))
    nav[:, 0], nav[:, 1], nav[:, 2], nav[:, 3], nav[:, 7] = t, t, 0.3, 1.0, 1.0    # 0.3 m beside the path, 1 m/s
    route = (np.array([[0.0, 0.0, 1.0], [59.5, 0.0, 1.0]]), 1.0)
    return run_metrics(t, e, _cols([1.0] * t.size), _cols([0] * t.size), np.zeros(t.size), [(59.5, 1)], True,
                       att=np.zeros((t.size, 3)) + [0.0, 0.0, 1.0], target=np.ones(t.size), nav=nav,
                       wrench=np.zeros((t.size, 6)), route=route)


def test_failure_reasons_one_by_one():
    assert failure_reasons(_good()) == [] and succeeded(_good())
    cases = {
        "missed_waypoint": lambda m: m.update(waypoint_misses=[{"waypoint": 2, "distance": 1.3}]),
        "not_complete": lambda m: m.update(complete=False),
        "circling": lambda m: m.update(circling=True),
        "non_finite": lambda m: m.update(non_finite_steps=1),
        "saturation": lambda m: m["heave"].update(saturated_share=0.06),
        "tracking_surge": lambda m: m["surge"].update(rms_steady=0.11),
        "tracking_heave": lambda m: m["heave"].update(rms_steady=0.26),
        "tracking_yaw": lambda m: m["yaw"].update(rms_steady=math.nan),     # NaN is not within a bound
        "tracking_path": lambda m: m.update(path_error_rms_short_legs=1.01),    # beyond the 1 m sphere's radius
        "attitude": lambda m: m.update(max_abs_pitch=0.51),
        "surfaced": lambda m: m.update(min_depth=-0.51),
    }
    assert set(cases) == set(REASONS)
    for reason, spoil in cases.items():
        m = _good()
        spoil(m)
        assert failure_reasons(m) == [reason], reason
        assert not succeeded(m)
    m = _good()
    m["heave"]["saturated_share"] = 0.05             # at the bound: not beyond it
    m["surge"]["rms_steady"] = 0.1
    m["path_error_rms_short_legs"] = 1.0
    assert succeeded(m)
    strict = FailureCriteria(max_saturated_share=0.01)
    assert failure_reasons(m, strict) == ["saturation"]


def test_all_reasons_are_counted_not_only_the_first():
    m = _good()
    m.update(circling=True, complete=False)
    m["yaw"]["rms_steady"] = 3.0
    assert failure_reasons(m) == ["not_complete", "circling", "tracking_yaw"]


def test_a_run_without_a_steady_sample_is_not_judged_on_tracking():
    m = run_metrics([0.0, 1.0], _cols([5.0, 5.0]), _cols([0.0, 0.0]), _cols([0, 0]), np.zeros(2), [], True)
    assert m["steady_steps"] == 0 and math.isnan(m["surge"]["rms_steady"])
    assert failure_reasons(m) == []


def test_errors_are_against_the_reference_handed_to_the_controller_and_arrivals_are_inside_the_spheres():
    from auv_fsmc.core.angles import wrap_pi
    from auv_fsmc.core.paths import config_dir
    from auv_fsmc.core.scenario import Scenario
    from auv_fsmc.core.simulator import simulate
    sc = Scenario.from_params_file(config_dir() / "paper_disturbed.yaml")   # the reference model in the loop
    r = simulate(sc)
    nav, ref = r.nav, r.ref
    np.testing.assert_allclose(r.error[:, 0], nav[:, 7] - ref[:, 4], atol=1e-12)         # u - u_d
    np.testing.assert_allclose(r.error[:, 1], nav[:, 3] - ref[:, 2], atol=1e-12)         # z - z_d
    np.testing.assert_allclose(r.error[:, 2], [wrap_pi(a) for a in nav[:, 6] - ref[:, 0]], atol=1e-12)
    m = r.metrics()
    R = sc.guidance["acceptance_radius"]
    assert len(m["waypoint_arrivals"]) == 5
    for a in m["waypoint_arrivals"]:     # entered this step: within one step's travel of the sphere
        assert R - 0.2 < a["distance"] <= R, a


def test_arrival_times_are_said_after_the_start_of_a_wall_clock_log():
    """A real driver stamps odometry with epoch time: the table says 12.5 s, not 1.8e9 s."""
    from auv_fsmc.core.metrics import format_table
    t0 = 1_797_714_414.0
    t = t0 + np.arange(0.0, 30.0, 0.1)
    z = np.zeros((t.size, 3))
    m = run_metrics(t, z, z, z.astype(bool), np.zeros(t.size), [(t0 + 12.5, 1), (t0 + 25.0, 2)], True)
    assert m["t_start"] == t0 and m["waypoint_arrivals"][0]["t"] == t0 + 12.5     # the stamps stay as they were
    table = format_table(m)
    assert "wp2 at 12.5 s, wp3 at 25.0 s" in table and "1797714" not in table


@pytest.mark.parametrize("complete", [False, True])
def test_total_variation_counts_only_jumps_between_samples_that_both_count(complete):
    """By hand: surge commands 0, 10, (a non-finite step), 10, 0, 4. The non-finite sample counts
    for nothing, so the jumps into and out of it are not counted: |10 - 0| + |0 - 10| (+ |4 - 0|
    unless the run is complete, when the last sample is its terminal one and does not count)."""
    t = np.arange(6) * 0.1
    tau = np.zeros((6, 3))
    tau[:, 0] = [0.0, 10.0, math.nan, 10.0, 0.0, 4.0]
    z = np.zeros((6, 3))
    m = run_metrics(t, z, tau, z.astype(bool), np.zeros(6), [], complete)
    assert m["non_finite_steps"] == 1
    assert m["surge"]["total_variation"] == pytest.approx(20.0 if complete else 24.0)
