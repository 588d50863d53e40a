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
