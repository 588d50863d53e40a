"""The three nodes in one process, lock-step: route completed, equal to the core, deterministic."""
import numpy as np
import pytest

pytest.importorskip("rclpy", exc_type=ImportError)

from auv_fsmc.core.paths import config_dir  # noqa: E402
from auv_fsmc.core.scenario import Scenario  # noqa: E402
from auv_fsmc.core.simulator import simulate  # noqa: E402
from auv_fsmc.apps.mission_runner import Mission  # noqa: E402

pytestmark = pytest.mark.ros


def ros_run(ros, params="paper.yaml", overrides=None):
    m = Mission(config_dir() / params, overrides, context=ros.context)
    try:
        return m.run(wall_limit=120.0), dict(m.plant.stats)
    finally:
        m.destroy()


def core_run(params="paper.yaml", overrides=None):
    return simulate(Scenario.from_params_file(config_dir() / params, overrides))


@pytest.fixture(scope="module")
def paper_pair():
    from rosutil import RosContext
    ctx = RosContext()
    try:
        return ros_run(ctx), core_run()
    finally:
        ctx.shutdown()


def test_the_nodes_complete_the_paper_route(paper_pair):
    (res, stats), _ = paper_pair
    assert res.complete
    assert [k for _, k in res.arrivals] == [1, 2, 3, 4, 5]
    m = res.metrics()
    # the bounds of the core's closed-loop test (test_simulator.py): the same numbers must come out
    assert m["heave"]["rms_after_transient"] < 0.05 and m["surge"]["rms_after_transient"] < 0.05
    assert m["cross_track_rms"] < 1.0
    assert stats["timeouts"] == 0       # every step was answered in time


def test_lockstep_run_reproduces_the_core_simulator(paper_pair):
    """Same series up to float rounding of the message conversions: the heading goes through a
    quaternion and back (~1e-16 rad each way) and stamps through integer nanoseconds; the loop is
    stable, so those roundings stay at 1e-9 or below instead of growing."""
    (res, _), core = paper_pair
    assert res.t.shape == core.t.shape
    np.testing.assert_allclose(res.t, core.t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res.nav, core.nav, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res.tau, core.tau, rtol=0, atol=1e-7)
    np.testing.assert_allclose(res.B, core.B, rtol=0, atol=1e-9)
    assert [k for _, k in res.arrivals] == [k for _, k in core.arrivals]
    np.testing.assert_allclose([t for t, _ in res.arrivals], [t for t, _ in core.arrivals], atol=1e-9)


@pytest.mark.parametrize("mode", ["smc_tanh", "pid"])
def test_disturbed_mismatched_case_equals_the_core_too(ros, mode):
    ov = {"fsmc_controller": {"mode": mode}, "plant_sim": {"noise_position": 0.02, "seed": 5}}
    res, _ = ros_run(ros, "paper_disturbed.yaml", ov)
    core = core_run("paper_disturbed.yaml", ov)
    assert res.complete and core.complete
    np.testing.assert_allclose(res.nav, core.nav, rtol=0, atol=1e-8)


def test_with_the_controllers_law_compiled_the_nodes_fly_the_same_mission_bit_for_bit(ros, paper_pair, monkeypatch):
    """AUV_FSMC_KERNELS=numba: the controller node steps its law in one compiled call per message on flat
    buffers (core/control.py's FlatControlStep); the run is the CPython node's, bit for bit."""
    from auv_fsmc.core import kernels
    if not kernels.numba_available():
        pytest.skip("numba (the fast extra) is not installed")
    monkeypatch.setenv(kernels.ENV, "numba")
    m = Mission(config_dir() / "paper.yaml", None, context=ros.context)
    try:
        assert m.controller.ctrl._flat is not None         # the law did run compiled
        res = m.run(wall_limit=120.0)
    finally:
        m.destroy()
    (first, _), _ = paper_pair
    np.testing.assert_array_equal(res.nav, first.nav)
    np.testing.assert_array_equal(res.tau, first.tau)


def test_two_lockstep_runs_are_identical(ros, paper_pair):
    (first, _), _ = paper_pair
    second, _ = ros_run(ros)
    np.testing.assert_array_equal(first.nav, second.nav)
    np.testing.assert_array_equal(first.tau, second.tau)


def test_the_6dof_vehicle_from_rest_in_a_half_metre_current_through_the_nodes_is_the_cores_good_flight(ros):
    """config/paper_6dof_current.yaml (0.5 m/s from 45 degrees, 30 % mismatch, the water-relative observer in the
    controller node): the nodes fly the core's run to 1e-9, and that run enters every sphere on the true track
    with test_simulator.py's bounds."""
    from test_simulator import assert_good_flight_in_current
    res, stats = ros_run(ros, "paper_6dof_current.yaml")
    sc = Scenario.from_params_file(config_dir() / "paper_6dof_current.yaml")
    core = simulate(sc)
    assert res.complete and res.nav.shape == core.nav.shape and stats["timeouts"] == 0
    np.testing.assert_allclose(res.nav, core.nav, rtol=0, atol=1e-9)
    assert_good_flight_in_current(sc, res)
