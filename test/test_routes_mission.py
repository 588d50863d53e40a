"""Routes beyond the paper's, flown through the three nodes: a first leg behind the start and
vertical legs completed with every waypoint inside its sphere (as the core flies them); a
waypoint the vehicle cannot make is reported missed, and mission_runner exits 1."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("rclpy", exc_type=ImportError)

from auv_fsmc.core.paths import config_dir  # noqa: E402
from auv_fsmc.core.scenario import Scenario  # noqa: E402
from auv_fsmc.core.simulator import simulate  # noqa: E402
from auv_fsmc.recording.report import write_report  # noqa: E402
from rosutil import record_mission  # noqa: E402

BIN = Path(sys.executable).parent
pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_vertical_legs_and_a_leg_behind_the_start_through_the_nodes(tmp_path_factory, tmp_path):
    bag, res, _ = record_mission(tmp_path_factory, "route_checks.yaml")
    sc = Scenario.from_params_file(config_dir() / "route_checks.yaml")
    core = simulate(sc)
    w = sc.guidance["waypoints"]
    wps = np.array([w[i:i + 3] for i in range(0, len(w), 3)])
    R = sc.guidance["acceptance_radius"]
    assert res.complete and res.misses == [] and not res.circling
    assert [i for _, i in res.arrivals] == list(range(1, len(wps)))
    for t, i in res.arrivals:                       # inside the sphere at the step it was reached
        k = int(np.argmin(abs(res.t - t)))
        assert np.linalg.norm(res.nav[k, 1:4] - wps[i]) <= R
    np.testing.assert_allclose([t for t, _ in res.arrivals], [t for t, _ in core.arrivals], atol=1e-9)
    files = write_report([bag], tmp_path / "report")
    text = Path(files["markdown"]).read_text()
    assert "mission complete (every waypoint reached)" in text and "missed: none" in text


def test_a_missed_waypoint_is_reported_and_mission_runner_exits_1(tmp_path):
    params = tmp_path / "missed.yaml"
    params.write_text(yaml.safe_dump({"los_guidance": {"ros__parameters": {
        "waypoints": [0.0, 0.0, 1.0, 20.0, 0.0, 1.0, 20.5, 1.0, 1.0, 40.0, 0.0, 1.0], "acceptance_radius": 0.4,
        "speed_profile": "cruise", "reference_model": "none"}}}))
    p = subprocess.run([str(BIN / "mission_runner"), "--quiet", "--no-record", "--params-file", str(params),
                        "--out", str(tmp_path / "run")], capture_output=True, text=True, timeout=300)
    assert p.returncode == 1, p.stdout + p.stderr
    assert "COMPLETE WITH MISSES" in p.stdout and "missed: wp3 by" in p.stdout and "reached: wp2" in p.stdout
    assert "Traceback" not in p.stderr


@pytest.mark.parametrize("params", ["paper.yaml", "paper_disturbed.yaml"])
@pytest.mark.parametrize("mode", ["smc_tanh", "fsmc"])
def test_the_6dof_vehicle_flies_the_paper_route_well_through_the_nodes(tmp_path_factory, tmp_path, mode, params):
    from test_simulator import _good_6dof_tracking
    over = {"plant_sim": {"model": "fossen6dof"}, "fsmc_controller": {"mode": mode}}
    bag, res, _ = record_mission(tmp_path_factory, params, over)
    files = write_report([bag], tmp_path / "report")
    text = Path(files["markdown"]).read_text()
    assert "attitude" in files and "attitude: max |roll|" in text
    sc = Scenario.from_params_file(config_dir() / params, over)
    core = simulate(sc)
    np.testing.assert_allclose(res.nav, core.nav, rtol=0, atol=1e-9)     # lock-step: the core's run
    res.nav_true = res.nav                                                 # no odometry noise here
    _good_6dof_tracking(res, sc)
    m = res.metrics()                                                      # the report shows it
    assert m["max_abs_roll"] == pytest.approx(np.abs(res.nav[:, 4]).max()) and m["max_abs_roll"] <= 0.35
    assert m["max_abs_pitch"] == pytest.approx(np.abs(res.nav[:, 5]).max()) and m["max_abs_pitch"] <= 0.35
    assert m["min_depth"] == pytest.approx(res.nav[:, 3].min()) and m["min_depth"] >= -0.3
