"""Hostile time on the domain: /clock messages a hostile publisher may send (negative, far
future, back to zero) never stop a node; the nodes go on answering."""
import time

import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402

from auv_fsmc.nodes.fsmc_controller import FsmcControllerNode  # noqa: E402
from auv_fsmc.nodes.los_guidance import LosGuidanceNode  # noqa: E402
from auv_fsmc.nodes.plant_sim import PlantSim  # noqa: E402
from auv_fsmc.nodes.runtime import make_executor  # noqa: E402
from auv_fsmc.nodes.thruster_allocator import ThrusterAllocatorNode  # noqa: E402
from auv_fsmc.wire import qos  # noqa: E402

pytestmark = pytest.mark.ros


def test_a_negative_clock_stops_no_node(ros):
    sim = [Parameter("use_sim_time", value=True)]
    nodes = [PlantSim(context=ros.context, parameter_overrides=sim),
             LosGuidanceNode(context=ros.context, parameter_overrides=sim),
             FsmcControllerNode(context=ros.context, parameter_overrides=sim),
             ThrusterAllocatorNode(context=ros.context, parameter_overrides=sim)]
    nodes[0].hold = True                 # the plant publishes no /clock of its own here
    hostile = rclpy.create_node("hostile", context=ros.context)
    pub = hostile.create_publisher(Clock, "/clock", qos.CLOCK)
    odom = []
    hostile.create_subscription(Odometry, "odom", odom.append, qos.DATA)
    ex = make_executor(context=ros.context)
    for n in nodes + [hostile]:
        ex.add_node(n)
    try:
        end = time.monotonic() + 30
        while time.monotonic() < end and pub.get_subscription_count() < len(nodes):
            ex.spin_once(timeout_sec=0.05)
        for sec, nsec in ((2**31 - 1, 0), (0, 0), (-1, 0), (-2**31, 999_999_999), (5, 0)):
            m = Clock()
            m.clock.sec, m.clock.nanosec = sec, nsec
            pub.publish(m)
            for _ in range(10):
                ex.spin_once(timeout_sec=0.02)       # a node's exception would be raised here
        end = time.monotonic() + 30
        while time.monotonic() < end and not all(n.clock_rejected >= 2 for n in nodes):
            ex.spin_once(timeout_sec=0.05)
        assert all(n.clock_rejected == 2 for n in nodes), [n.clock_rejected for n in nodes]
        assert all(n.get_clock().now().nanoseconds == 5 * 10**9 for n in nodes)   # the good ones still count
    finally:
        ex.shutdown()
        for n in nodes + [hostile]:
            n.destroy_node()


def test_a_plant_restarted_from_zero_is_followed_and_the_route_flown_again(ros):
    """The plant killed at sim 40 s and started again from t = 0 at the start: guidance and
    controller adopt its stream (after its re-sends), the route starts again from waypoint 1 with no
    outliers counted, and the restarted vehicle reaches every waypoint (it used to be reported
    complete without visiting waypoints 2 and 3, with 280 outliers)."""
    from auv_fsmc.core.paths import config_dir
    args = ["--ros-args", "--params-file", str(config_dir() / "paper.yaml")]
    g = LosGuidanceNode(context=ros.context, cli_args=args)
    c = FsmcControllerNode(context=ros.context, cli_args=args)
    plant = PlantSim(context=ros.context, cli_args=args)
    ex = make_executor(context=ros.context)
    for n in (g, c, plant):
        ex.add_node(n)
    try:
        end = time.monotonic() + 120
        while time.monotonic() < end and plant.plant.t < 40.0:
            ex.spin_once(timeout_sec=0.05)
        assert plant.plant.t >= 40.0 and len(g.g.arrivals) >= 2
        ex.remove_node(plant)
        plant.destroy_node()
        plant = PlantSim(context=ros.context, cli_args=args)        # t = 0 at the start again
        ex.add_node(plant)
        track = []
        watcher = rclpy.create_node("watcher", context=ros.context)
        watcher.create_subscription(Odometry, "odom", lambda m: track.append(
            (m.pose.pose.position.y, m.pose.pose.position.x, -m.pose.pose.position.z)), qos.DATA)   # ENU -> NED
        ex.add_node(watcher)
        end = time.monotonic() + 180
        while time.monotonic() < end and not g.complete:
            ex.spin_once(timeout_sec=0.05)
        assert g.complete and g.g.outcome == "complete", (g.stats, plant.plant.t)
        assert [k for _, k in g.g.arrivals] == [1, 2, 3, 4, 5]
        # the restarted flight is a mission from the start: each waypoint reached when the core's
        # mission reaches it (to the steps lost to the restart and the fuzzy weights it had learnt)
        from auv_fsmc.core.scenario import Scenario
        from auv_fsmc.core.simulator import simulate
        core = simulate(Scenario.from_params_file(config_dir() / "paper.yaml"))
        for (t, _), (t_core, _) in zip(g.g.arrivals, core.arrivals):
            assert abs(t - t_core) <= 1.5, (g.g.arrivals, core.arrivals)
        import numpy as np
        tr = np.array(track)
        for wp in np.array(g.p["waypoints"]).reshape(-1, 3)[1:]:    # the restarted vehicle entered every sphere
            assert np.min(np.linalg.norm(tr - wp, axis=1)) <= g.g.R, wp
        ex.remove_node(watcher)
        watcher.destroy_node()
        assert g.stats["odom_outliers"] == 0 and g.gate.backwards_resyncs == 1
        assert c.gate.resyncs == 1 and c.stats["commands"] > 900
        assert plant.stats["timeouts"] <= 2          # the controller came back within the command timeout
    finally:
        ex.shutdown()
        for n in (g, c, plant):
            n.destroy_node()
