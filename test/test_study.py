"""The study's outcomes that docs/results.md reports, and the campaign's reproducibility."""
import pytest

from auv_fsmc.core.guidance import Reference
from auv_fsmc.core.metrics import DOF_NAMES
from auv_fsmc.core.paths import config_dir
from auv_fsmc.core.scenario import Scenario
from auv_fsmc.core.simulator import simulate, simulate_hold
from auv_fsmc.study import campaign as C

DISTURBED = config_dir() / "paper_disturbed.yaml"


def hold(mode):
    sc = Scenario.from_params_file(DISTURBED, {"fsmc_controller": {"mode": mode}})
    return simulate_hold(sc, Reference(0.0, 0.5, 0.0, 2.0, 0.0, 0.0), 300.0).metrics(t_transient=100.0)


def test_station_keeping_fsmc_is_five_times_better_than_tanh_and_sign_chatters():
    """FSMC's station-keeping error is that of its adaptation lag; smc_tanh's is its boundary-layer
    offset phi atanh(d/k) / lam, halved in heave when phi went from 0.1 to 0.055 for a damped loop
    (docs/control.md): the ratio is about 15x in surge and yaw and 8x in heave (it was 15x with the
    under-damped phi), so the test asks 5x, and docs/results.md reports the 10x claim's verdict."""
    f, t, s = hold("fsmc"), hold("smc_tanh"), hold("smc_sign")
    for d in DOF_NAMES:
        assert f[d]["rms_after_transient"] * 5 <= t[d]["rms_after_transient"], d
        assert s[d]["total_variation"] > 30 * t[d]["total_variation"], d


def test_on_the_route_fsmc_beats_tanh_in_speed_and_depth():
    m = {mode: simulate(Scenario.from_params_file(DISTURBED, {"fsmc_controller": {"mode": mode}})).metrics()
         for mode in ("smc_sign", "smc_tanh", "fsmc")}
    assert all(x["complete"] for x in m.values())
    assert m["fsmc"]["heave"]["rms_after_transient"] * 3 < m["smc_tanh"]["heave"]["rms_after_transient"]
    assert m["fsmc"]["surge"]["rms_after_transient"] < m["smc_tanh"]["surge"]["rms_after_transient"]
    for d in DOF_NAMES:   # and sgn chatters on the route too
        assert m["smc_sign"][d]["total_variation"] > 30 * m["fsmc"][d]["total_variation"]


def test_campaign_is_reproducible_from_its_seeds_and_parallel_equals_serial():
    tl = C.tasks(3, seed=5, modes=("fsmc", "smc_tanh"))
    a = C.run_local(tl, workers=1)
    b = C.run_local(tl, workers=1)
    c = C.run_local(tl, workers=2)
    assert a == b == c
    other = C.run_local(C.tasks(3, seed=6, modes=("fsmc", "smc_tanh")), workers=1)
    assert a != other
    s = C.summarise(a)
    assert s["fsmc"]["runs"] == 3 and "heave.rms_steady" in s["fsmc"]


def test_dask_gives_the_same_results_as_the_local_run():
    pytest.importorskip("dask.distributed")
    tl = C.tasks(2, seed=9, modes=("fsmc",))
    assert C.run_dask(tl) == C.run_local(tl, workers=1)


# -- failures in the campaign, paired statistics, the study file and page -------------------

import json  # noqa: E402

import numpy as np  # noqa: E402

from auv_fsmc.core.errors import ConfigError  # noqa: E402
from auv_fsmc.study import stats as S  # noqa: E402
from auv_fsmc.study.scenarios import load  # noqa: E402


def test_a_run_that_misses_a_waypoint_or_circles_is_a_campaign_failure():
    # 0.3 m spheres with eq. 5 to the end of each leg (with waypoint capture FSMC enters even these)
    tight = {"los_guidance": {"acceptance_radius": 0.3, "waypoint_capture": False}}
    small = C.run_batch((str(DISTURBED), json.dumps(tight), 1, (0,), "fsmc"))[0]
    assert small["missed"] and "missed_waypoint" in small["reasons"] and not small["succeeded"]
    current = json.dumps({"plant_sim": {"current_ned": [0.0, 0.3, 0.0]}})
    circ = C.run_batch((str(DISTURBED), current, 1, (3,), "smc_tanh"))[0]
    assert circ["circling"] and "circling" in circ["reasons"] and not circ["succeeded"]
    s = C.summarise([small, circ])
    assert s["fsmc"]["failures"] == 1 and s["fsmc"]["by_reason"]["missed_waypoint"] == 1
    assert s["smc_tanh"]["by_reason"]["circling"] == 1 and s["fsmc"]["missed_by_waypoint"] == {small["missed"][0]: 1}


def _rows(n=40, seed=3):
    rng = np.random.default_rng(seed)
    a = rng.lognormal(0.0, 2.0, n)          # a wide spread: pairing by anything but the index shows
    rows = [{"index": i, "mode": "fsmc", "succeeded": True, "surge.rms_steady": a[i]} for i in range(n)]
    rows += [{"index": i, "mode": "pid", "succeeded": True, "surge.rms_steady": 2.0 * a[i]} for i in range(n)]
    rng.shuffle(rows)
    return rows


def test_ratios_are_paired_by_scenario_and_failed_pairs_are_left_out():
    rows = _rows()
    r = S.paired_ratios(rows, metrics=("surge.rms_steady",))[0]
    assert (r["n"], r["median"], r["lo"], r["hi"], r["verdict"]) == (40, 2.0, 2.0, 2.0, "lower")
    bad = next(x for x in rows if x["mode"] == "pid" and x["index"] == 7)
    bad.update(succeeded=False, **{"surge.rms_steady": 1e6})
    r = S.paired_ratios(rows, metrics=("surge.rms_steady",))[0]
    assert r["n"] == 39 and r["median"] == 2.0


def test_the_bootstrap_ci_of_a_median_has_the_asymptotic_width():
    """For N(0, 1) samples of 400 the median's standard error is sqrt(pi/2)/sqrt(n) = 0.0627: the
    95 % CI is about 2 x 1.96 x 0.0627 = 0.246 wide, and contains the sample median."""
    v = np.random.default_rng(11).normal(size=400)
    med, lo, hi = S.median_ci(v, seed=1)
    assert lo < med < hi and med == np.median(v)
    assert 0.7 * 0.246 < hi - lo < 1.3 * 0.246
    assert S.median_ci([3.0] * 5) == (3.0, 3.0, 3.0)


def test_verdicts_by_hand():
    assert S.verdict(1.2, 1.05, 1.3, 20) == "lower"
    assert S.verdict(1.05, 1.01, 1.09, 20) == "within 10 %"
    assert S.verdict(0.8, 0.7, 0.88, 20) == "higher"
    assert S.verdict(0.95, 0.93, 0.97, 20) == "within 10 %"
    assert S.verdict(1.0, 0.9, 1.1, 20) == "not resolved"
    assert S.verdict(3.0, 2.0, 4.0, S.MIN_PAIRS - 1) == "too few pairs"


def test_the_shipped_study_file_loads_and_a_typo_names_itself(tmp_path):
    seed, scs = load()
    assert seed == 1 and {"paper_raw_los", "paper_reference", "lawnmower", "cross_current_los", "cross_current_ilos",
                          "disturbance_x3", "mismatch_50", "six_dof", "station_keeping"} <= {s.name for s in scs}
    base = {"name": "x", "title": "X", "params": "paper_disturbed.yaml", "runner": "core", "campaign": 0}
    for change, needle in (({"overrides": {"los_guidance": {"lookahed": 4.0}}}, "lookahead"),
                           ({"runner": "rosbag"}, "runner"), ({"campain": 3}, "campain"),
                           ({"campaign": -1}, "campaign"), ({"runner": "hold"}, "hold"),
                           ({"params": "nope.yaml"}, "nope.yaml"),
                           ({"overrides": {"fsmc_controller": {"mode": "lqr"}}}, "mode")):
        f = tmp_path / "s.yaml"
        f.write_text(json.dumps({"scenarios": [{**base, **change}]}))
        with pytest.raises(ConfigError, match=needle):
            load(f)


def test_the_study_page_is_computed_with_thresholds_and_figures(tmp_path):
    from auv_fsmc.study import paper_study
    rc = paper_study.main(["--docs", str(tmp_path / "docs"), "--out", str(tmp_path / "runs"), "--only",
                           "paper_reference", "station_keeping", "--campaign-scale", "0.02"])
    assert rc == 0
    page = (tmp_path / "docs" / "results.md").read_text()
    assert "Campaign sizes scaled by 0.02" in page
    assert "| Station keeping: FSMC at least 10× below smc_tanh in every DOF | steady RMS smc_tanh / fsmc ≥ 10" in page
    assert "## The paper's case, with the reference model" in page and "Where FSMC does not win" in page
    assert "A run **fails** for: a missed waypoint" in page
    assert (tmp_path / "docs" / "figures" / "campaign_paper_reference.png").stat().st_size > 10_000


def test_paired_ratios_leave_out_failed_references_and_zero_references():
    """By hand: five draws; the reference (fsmc) failed draw 1 and has a zero metric in draw 2 (an
    inf ratio); the other mode failed draw 3. Only draws 0 and 4 pair: ratios 2 and 4, median 3."""
    rows = []
    ref = [1.0, 5.0, 0.0, 1.0, 1.0]
    other = [2.0, 100.0, 7.0, 9.0, 4.0]
    for i in range(5):
        rows.append({"mode": "fsmc", "index": i, "succeeded": i != 1, "surge.rms_steady": ref[i]})
        rows.append({"mode": "pid", "index": i, "succeeded": i != 3, "surge.rms_steady": other[i]})
    (r,) = S.paired_ratios(rows, metrics=("surge.rms_steady",))
    assert r["n"] == 2 and r["median"] == pytest.approx(3.0)


@pytest.mark.parametrize("params,overrides", [(None, {}), ("remus_survey_disturbed.yaml", {}), ("paper_nav.yaml", {}),
                                              (None, {"plant_sim": {"model": "fossen6dof"}})])
def test_a_campaign_draw_is_the_scenario_its_overrides_make_from_the_file(params, overrides):
    """campaign.scenario builds each draw from the base Scenario (Scenario.replaced: only the sections the draw
    touches validated again): every parameter of every node equals the Scenario read from the params file with
    the base's and the draw's overrides, over many draws (the sensors' and the filter's too, with navigation)."""
    path = config_dir() / params if params else None
    for mode in ("fsmc", "pid"):
        base = Scenario.from_params_file(path, C._overrides(overrides, mode))
        for i in range(12):
            ov = C._overrides(overrides, mode)
            for node, v in C.draw(5, i, base).items():
                ov.setdefault(node, {}).update(v)
            assert C.scenario(path, 5, i, mode, overrides, base) == Scenario.from_params_file(path, ov)


def test_a_replaced_scenario_validates_what_it_replaces():
    """An override out of range, of a parameter that does not exist or of a node that does not exist is refused,
    naming it; two nodes that only fail together (the allocator on another vehicle) too."""
    sc = Scenario.from_params_file()
    with pytest.raises(ConfigError, match="dt"):
        sc.replaced({"plant_sim": {"dt": -1.0}})
    with pytest.raises(ConfigError, match="lookahed"):
        sc.replaced({"los_guidance": {"lookahed": 3.0}})
    with pytest.raises(ConfigError, match="plant_simm"):
        sc.replaced({"plant_simm": {"dt": 0.1}})
    remus = Scenario.from_params_file(config_dir() / "remus_survey.yaml")
    with pytest.raises(ConfigError, match="vehicle_file"):
        remus.replaced({"thruster_allocator": {"vehicle_file": "vehicles/paper.yaml"}})
    assert sc.replaced({"plant_sim": {"dt": 0.05}}).plant["dt"] == 0.05 and sc.plant["dt"] == 0.1
