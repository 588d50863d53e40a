"""Failures put where they belong: the guidance geometry check (core/guidance_check.py), the waypoint
capture that fixes the paper's short first leg, failure causes in a campaign, and the all-draw
success rates and selection rule of the study's statistics."""
import json
import math

import pytest

from auv_fsmc.core.guidance_check import reference_misses
from auv_fsmc.core.scenario import Scenario
from auv_fsmc.study import campaign, stats

# a 2 m first leg (shorter than the 4 m look-ahead), a start 1 m across it, spheres of 0.3 m: eq. 5 converges to the
# path over about a look-ahead of track and passes the waypoint about 0.5 m off
SHORT = {"los_guidance": {"waypoints": [0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 30.0, 0.0, 0.0], "acceptance_radius": 0.3,
                          "reference_model": "none", "speed_profile": "cruise"},
         "plant_sim": {"initial_position_ned": [0.0, 1.0, 0.0], "t_max": 60.0}}


def _short(capture, **plant):
    ov = {k: dict(v) for k, v in SHORT.items()}
    ov["los_guidance"]["waypoint_capture"] = capture
    ov["plant_sim"].update(plant)
    return Scenario.from_params_file(None, ov)


def test_eq5_on_a_leg_shorter_than_the_lookahead_passes_the_waypoint_off_its_sphere_and_capture_enters_it():
    """The ideal vehicle (the reference flown exactly) misses waypoint 1 with the paper's eq. 5 to the end of the
    leg, and reaches every waypoint when the look-ahead is bounded by the leg; a start on the track reaches them
    either way (the check is not a rule that always says "missed")."""
    on_track = [0.0, 0.0, 0.0]
    assert reference_misses([_short(False), _short(False, initial_position_ned=on_track)]) == ([[1], []], [True, True])
    assert reference_misses([_short(True), _short(True, initial_position_ned=on_track)]) == ([[], []], [True, True])


def test_the_check_of_many_scenarios_is_each_ones_own_check():
    starts = ([0.0, 1.0, 0.0], [0.0, -0.2, 0.5], [-1.0, 0.6, 0.0])
    scs = [_short(False, initial_position_ned=p) for p in starts]
    assert reference_misses(scs)[0] == [reference_misses([sc])[0][0] for sc in scs]
    with pytest.raises(ValueError, match="los_guidance parameters differ"):
        reference_misses([_short(False), _short(True)])


@pytest.mark.parametrize("reasons,missed,gm,expected", [
    ([], [], [], None),
    (["missed_waypoint"], [1], [1], "guidance"),
    (["missed_waypoint"], [1, 3], [1], "control"),            # one of them the reference reached
    (["missed_waypoint"], [1], [], "control"),
    (["missed_waypoint", "saturation"], [1], [1], "control"),  # it also failed on its own account
    (["tracking_yaw"], [], [2], "control"),
])
def test_a_failure_is_the_guidances_only_when_the_reference_missed_every_waypoint_the_run_missed(
        reasons, missed, gm, expected):
    assert campaign.failure_cause(reasons, missed, gm) == expected


@pytest.mark.parametrize("reasons,missed,gm,odo,expected", [
    (["missed_waypoint"], [5], [], [], "navigation"),           # the odometry entered it, the true track did not
    (["missed_waypoint"], [1, 5], [1], [], "navigation"),       # one the reference missed, one the odometry's
    (["missed_waypoint"], [5], [], [5], "control"),             # missed on both accounts
    (["missed_waypoint"], [3, 5], [], [3], "control"),
    (["missed_waypoint"], [1], [1], [1], "guidance"),
    (["missed_waypoint", "tracking_heave"], [5], [], [], "control"),
])
def test_a_miss_the_odometry_called_reached_is_the_navigations(reasons, missed, gm, odo, expected):
    assert campaign.failure_cause(reasons, missed, gm, odo) == expected


def test_a_campaign_counts_a_draw_whose_reference_never_enters_a_sphere_as_guidance():
    """Three draws around the short-leg route (starts within 1 m): with eq. 5 to the end of the leg every missed
    waypoint 1 that the reference misses too is counted as guidance, not as the controller's; with capture the
    reference enters every sphere, so nothing is the guidance's."""
    rows = {}
    for capture in (False, True):
        ov = {k: dict(v) for k, v in SHORT.items()}
        ov["los_guidance"]["waypoint_capture"] = capture
        rows[capture] = campaign.run_batch((None, json.dumps(ov), 3, tuple(range(3)), "fsmc"))
    off = rows[False]
    assert any(1 in r["guidance_missed"] for r in off)
    for r in off:
        if r["cause"] == "guidance":
            assert r["missed"] and set(r["missed"]) <= set(r["guidance_missed"])
    assert any(r["cause"] == "guidance" for r in off)
    assert all(not r["guidance_missed"] and r["cause"] != "guidance" for r in rows[True])
    s = campaign.summarise(off)["fsmc"]
    assert s["by_cause"]["guidance"] == sum(r["cause"] == "guidance" for r in off)
    assert s["by_cause"]["guidance"] + s["by_cause"]["navigation"] + s["by_cause"]["control"] == s["failures"]


def test_the_success_rate_interval_is_wilsons():
    """By hand: 8 of 10, z = 1.96: centre (0.8 + z²/20) / (1 + z²/10) = 0.7167, half width
    z sqrt(0.016 + z²/400) / (1 + z²/10) = 0.2266."""
    rate, lo, hi = stats.success_ci(8, 10)
    assert rate == 0.8 and lo == pytest.approx(0.4902, abs=1e-4) and hi == pytest.approx(0.9433, abs=1e-4)
    assert stats.success_ci(10, 10)[2] == pytest.approx(1.0) and stats.success_ci(0, 10)[1] == pytest.approx(0.0)


def test_a_ratio_over_a_few_of_many_draws_gets_no_verdict():
    """Four pairs of 200 draws with a tight interval far from 1: a selection, not a finding; the same with 150 of
    200 is a verdict."""
    assert stats.verdict(2.0, 1.8, 2.2, 4, 200) == "too few pairs"
    assert stats.verdict(2.0, 1.8, 2.2, 90, 200) == "too few pairs"
    assert stats.verdict(2.0, 1.8, 2.2, 150, 200) == "lower"
    rows = [{"index": i, "mode": m, "succeeded": m == "fsmc" or i < 4, "x": 1.0 + (m == "pid")}
            for i in range(20) for m in ("fsmc", "pid")]
    r = stats.paired_ratios(rows, metrics=("x",))[0]
    assert (r["n"], r["draws"], r["verdict"]) == (4, 20, "too few pairs") and math.isclose(r["median"], 2.0)


def test_the_ideal_flight_is_one_guidance_s_first_flight_only():
    """fastloop.fly_reference flies a fresh guidance (the check's answer: waypoint 1 missed, the route done) and
    refuses one that has flown, whose state would carry into the flight."""
    from auv_fsmc.core.fastloop import fly_reference
    from auv_fsmc.core.scenario import make_guidance
    sc = _short(False)
    p = sc.plant
    start = (*p["initial_position_ned"], p["initial_euler"][2], p["initial_velocity"][0])
    g = fly_reference(make_guidance(sc.guidance), start, p["dt"], 601)
    assert g.complete and [i for i, _ in g.misses] == [1]
    with pytest.raises(ValueError, match="fresh"):
        fly_reference(g, start, p["dt"], 601)
