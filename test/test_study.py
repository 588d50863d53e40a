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
    assert s["fsmc"]["runs"] == 3 and "heave.rms_after_transient" in s["fsmc"]


def test_dask_gives_the_same_results_as_the_local_run():
    pytest.importorskip("dask.distributed")
    tl = C.tasks(2, seed=9, modes=("fsmc",))
    assert C.run_dask(tl) == C.run_local(tl, workers=1)
