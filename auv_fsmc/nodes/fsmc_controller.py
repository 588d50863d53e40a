"""fsmc_controller: SMC / FSMC (auv_fsmc.core.control) between odom + reference and cmd_wrench.

A command is computed when the odom for t_k and the reference stamped t_k are both held
(lock-step, whichever arrives last triggers it). A reference that does not come stamped
per odom (a hand-made set-point, another planner) is used as the latest set-point while it
is younger than input_timeout. A repeated odom stamp is answered with the cached command.
With no fresh odom for input_timeout the node commands zero wrench and says so.
"""
import sys
import time
from collections import Counter

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rclpy.node import Node
from sensor_msgs.msg import JointState

from ..core.control import DOFS
from ..core.params import CONTROLLER
from ..core.paths import resolve_config
from ..core.scenario import controller_config
from ..core.control import SlidingModeController
from ..core.vehicle import load_vehicle
from . import qos
from .messages import (BadMessage, controller_state_names, controller_state_values, fill_wrench,
                       odometry_to_nav, reference_from_msg, stamp_to_ns)
from .ros_params import check_update, declare_schema
from .runtime import main_for

ZERO = (0.0,) * 6


class FsmcControllerNode(Node):
    def __init__(self, **kwargs):
        super().__init__("fsmc_controller", **kwargs)
        self.p = declare_schema(self, CONTROLLER)
        self.vehicle = load_vehicle(resolve_config(self.p["vehicle_file"]))
        self.ctrl = SlidingModeController(controller_config(self.p, self.vehicle))
        self.pub_cmd = self.create_publisher(WrenchStamped, "cmd_wrench", qos.DATA)
        self.pub_state = self.create_publisher(JointState, "controller/state", qos.DATA)
        self.create_subscription(Odometry, "odom", self._on_odom, qos.DATA)
        self.create_subscription(Odometry, "guidance/reference", self._on_ref, qos.DATA)
        self.add_on_set_parameters_callback(self._on_set)
        self._cmd = WrenchStamped()
        self._state = JointState(name=controller_state_names(DOFS))
        self._odom = None        # (stamp ns, NavState, wall time)
        self._ref = None         # (stamp ns, Reference, wall time)
        self._answered = None    # stamp ns of the last odom answered
        self._synced = False     # the reference source answers each odom stamp
        self._pending = None
        self.published = Counter()
        self.stale = False
        self.stats = {"commands": 0, "rejected_odom": 0, "rejected_reference": 0, "stale": 0}
        self.create_timer(0.1, self._check_stale, clock=RosClock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f"mode {self.p['mode']}")

    # -- parameters -----------------------------------------------------------------------
    def _on_set(self, params):
        ok, reason, vals = check_update(CONTROLLER, params)
        if ok and vals:
            self._pending = {**(self._pending or {}), **vals}   # applied at the next step
        return SetParametersResult(successful=ok, reason=reason)

    def _apply_pending(self):
        if self._pending:
            self.p.update(self._pending)
            self._pending = None
            self.ctrl.cfg = controller_config(self.p, self.vehicle)  # fuzzy weights are kept

    # -- inputs ---------------------------------------------------------------------------
    def _on_odom(self, msg):
        ns = stamp_to_ns(msg.header.stamp)
        if self._odom is not None and ns == self._odom[0]:
            if self._answered == ns:
                self._send(self.pub_cmd, self._cmd)     # a re-sent odom: same answer
            return
        try:
            if self._odom is not None and ns < self._odom[0]:
                raise BadMessage("odometry stamp went backwards")
            nav = odometry_to_nav(msg)
        except BadMessage as exc:
            self.stats["rejected_odom"] += 1
            self.get_logger().warn(f"odom rejected: {exc}", throttle_duration_sec=2.0)
            return
        self._odom = (ns, nav, time.monotonic())
        self._try_compute()

    def _on_ref(self, msg):
        try:
            ref = reference_from_msg(msg)
        except BadMessage as exc:
            self.stats["rejected_reference"] += 1
            self.get_logger().warn(f"reference rejected: {exc}", throttle_duration_sec=2.0)
            return
        self._ref = (stamp_to_ns(msg.header.stamp), ref, time.monotonic())
        self._try_compute()

    def _try_compute(self):
        if self._odom is None or self._ref is None or self._answered == self._odom[0]:
            return
        o_ns, nav, _ = self._odom
        r_ns, ref, r_wall = self._ref
        if r_ns == o_ns:
            self._synced = True
        elif self._synced or time.monotonic() - r_wall > self.p["input_timeout"]:
            return      # wait for the reference of this stamp / no usable set-point
        self._compute(o_ns, nav, ref)

    def _compute(self, ns, nav, ref):
        self._apply_pending()
        out = self.ctrl.step(nav, ref)
        fill_wrench(self._cmd, out.tau, ns, self.p["body_frame"])
        self._state.header.stamp = self._cmd.header.stamp
        self._state.position = controller_state_values(out, DOFS)
        self._answered = ns
        self.stale = False
        self.stats["commands"] += 1
        self._send(self.pub_cmd, self._cmd)
        self._send(self.pub_state, self._state)

    def _send(self, pub, msg):
        pub.publish(msg)
        self.published[pub.topic_name] += 1

    def _check_stale(self):
        if self._odom is None:
            return
        if time.monotonic() - self._odom[2] > self.p["input_timeout"]:
            if not self.stale:
                self.get_logger().warn(f"no odom for {self.p['input_timeout']} s: commanding zero wrench")
            self.stale = True
            self.stats["stale"] += 1
            fill_wrench(self._cmd, ZERO, self._odom[0], self.p["body_frame"])
            self._send(self.pub_cmd, self._cmd)

    @property
    def answered_ns(self):
        """Stamp [ns] of the last odometry answered with a command."""
        return self._answered

    def on_exit(self):
        # after SIGINT the context is down and /rosout unusable: plain stderr
        print(f"[{self.get_name()}] stopped: {self.stats}", file=sys.stderr)


def main(args=None):
    return main_for(FsmcControllerNode, "fsmc_controller", args)
