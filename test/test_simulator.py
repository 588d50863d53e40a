"""The core closed loop on the paper's route (section V)."""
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


def test_fossen6dof_plant_completes_the_route():
    res = run(plant_sim={"model": "fossen6dof"})
    assert res.complete
