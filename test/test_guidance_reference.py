"""The reference model in the closed loop: what the controller is handed on the paper's route
stays within the configured limits, is continuous across waypoint switches, and makes every
mode turn the same way at the heading reversal; `reference_model: none` is the paper's raw LOS."""
import numpy as np
import pytest

from auv_fsmc.core.paths import config_dir
from auv_fsmc.core.scenario import Scenario
from auv_fsmc.core.simulator import REF_FIELDS, simulate

COL = {name: i for i, name in enumerate(REF_FIELDS)}
EPS = 1e-12


def _run(mode, **guidance):
    sc = Scenario.from_params_file(config_dir() / "paper_disturbed.yaml",
                                   {"fsmc_controller": {"mode": mode}, "los_guidance": guidance})
    return sc, simulate(sc)


@pytest.fixture(scope="module")
def runs():
    return {mode: _run(mode) for mode in ("smc_sign", "smc_tanh", "fsmc")}


def test_the_reference_keeps_its_limits_and_is_continuous_across_switches(runs):
    for mode, (sc, res) in runs.items():
        g, ref, dt = sc.guidance, res.ref, np.diff(res.t)
        for dof, rate, acc in (("heading", "r_d", "r_dot_d"), ("depth", "z_dot_d", "z_ddot_d")):
            assert np.abs(ref[:, COL[rate]]).max() <= g[f"reference.{dof}.rate_max"] + EPS, (mode, dof)
            assert np.abs(ref[:, COL[acc]]).max() <= g[f"reference.{dof}.accel_max"] + EPS, (mode, dof)
        assert np.abs(ref[:, COL["u_dot_d"]]).max() <= g["reference.speed.rate_max"] + EPS
        # the outputs are one trajectory: no step anywhere, waypoint switches included
        dpsi = np.diff(np.unwrap(ref[:, COL["psi_d"]]))
        assert np.abs(dpsi).max() <= g["reference.heading.rate_max"] * dt.max() + 1e-9, mode
        assert np.abs(np.diff(ref[:, COL["z_d"]])).max() <= g["reference.depth.rate_max"] * dt.max() + 1e-9
        assert np.abs(np.diff(ref[:, COL["z_dot_d"]])).max() <= g["reference.depth.accel_max"] * dt.max() + 1e-9
        assert res.outcome == "complete" and not res.circling, mode


def test_every_mode_turns_the_same_way_at_the_reversal(runs):
    turns = {mode: np.unwrap(res.nav[:, 6])[-1] - res.nav[0, 6] for mode, (_, res) in runs.items()}
    assert all(t == pytest.approx(np.pi, abs=0.1) for t in turns.values()), turns   # starboard, half a turn


def test_the_mission_starts_on_the_sliding_surfaces_and_tracks_the_reference(runs):
    """Started at the vehicle's state, the reference hands the controller no step: the largest
    depth and heading errors of the whole run (start and switches included) are a few cm and
    mrad, against metres and radians for the paper's raw LOS."""
    _, res = runs["fsmc"]
    _, raw = _run("fsmc", reference_model="none", speed_profile="cruise")
    assert np.abs(res.error[:, 1]).max() < 0.05 and np.abs(res.error[:, 2]).max() < 0.05
    assert np.abs(raw.error[:, 1]).max() > 0.5 and np.abs(raw.error[:, 2]).max() > 3.0
    assert res.metrics()["yaw"]["rms_after_transient"] < 0.01 < 0.3 < raw.metrics()["yaw"]["rms_after_transient"]


def test_raw_los_is_the_papers_staircase():
    sc, res = _run("fsmc", reference_model="none", speed_profile="cruise")
    ref = res.ref
    assert np.abs(ref[:, [COL["r_dot_d"], COL["z_ddot_d"], COL["u_dot_d"]]]).max() == 0.0
    assert np.abs(np.diff(np.unwrap(ref[:, COL["psi_d"]]))).max() > 3.0       # the reversal in one sample
    assert np.all(ref[:-1, COL["u_d"]] == sc.guidance["cruise_speed"])
