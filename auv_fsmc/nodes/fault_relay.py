"""fault_relay: passes a topic on with faults, to test what the nodes do about them.

Drops a fraction of the messages at random (seeded), delays the rest by a fixed time and
optionally corrupts some (NaN in the pose). Use with remapping, e.g. plant_sim publishing
`odom_raw`: `fault_relay --ros-args -p input:=odom_raw -p output:=odom -p drop:=0.2 -p delay:=0.05`.
"""
import math
import time
from collections import deque

import numpy as np
from nav_msgs.msg import Odometry
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rclpy.node import Node

from ..wire import qos
from .runtime import main_for
from .clock_guard import guard_clock


class FaultRelay(Node):
    def __init__(self, **kwargs):
        super().__init__("fault_relay", **kwargs)
        guard_clock(self)
        self.input = self.declare_parameter("input", "odom_raw").value
        self.output = self.declare_parameter("output", "odom").value
        self.drop = float(self.declare_parameter("drop", 0.2).value)
        self.delay = float(self.declare_parameter("delay", 0.05).value)
        self.corrupt = float(self.declare_parameter("corrupt", 0.0).value)
        self.rng = np.random.default_rng(int(self.declare_parameter("seed", 1).value))
        self.pub = self.create_publisher(Odometry, self.output, qos.DATA)
        self.create_subscription(Odometry, self.input, self._on, qos.DATA)
        self.queue = deque()
        self.counts = {"in": 0, "dropped": 0, "corrupted": 0, "out": 0}
        self.create_timer(0.002, self._release, clock=RosClock(clock_type=ClockType.STEADY_TIME))

    def _on(self, msg):
        self.counts["in"] += 1
        if self.rng.random() < self.drop:
            self.counts["dropped"] += 1
            return
        if self.rng.random() < self.corrupt:
            self.counts["corrupted"] += 1
            msg.pose.pose.position.x = math.nan
        self.queue.append((time.monotonic() + self.delay, msg))
        if self.delay <= 0.0:
            self._release()

    def _release(self):
        now = time.monotonic()
        while self.queue and self.queue[0][0] <= now:
            self.pub.publish(self.queue.popleft()[1])
            self.counts["out"] += 1


def main(args=None):
    return main_for(FaultRelay, "fault_relay", args)
