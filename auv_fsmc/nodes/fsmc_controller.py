"""fsmc_controller: SMC / FSMC (auv_fsmc.core.control) between odom + reference and cmd_wrench.

A command is computed when the odom for t_k and the reference stamped t_k are both held
(lock-step, whichever arrives last triggers it). A reference that does not come stamped
per odom (a hand-made set-point, another planner) is used as the latest set-point while it
is younger than input_timeout. A repeated odom stamp is answered with the cached command.

Faults: an odom with NaN/inf, a non-unit quaternion or wrong frames is rejected, counted
and answered with zero wrench (so a lock-step plant does not stall); a backwards stamp is
rejected. With odom but no usable reference for input_timeout the node gives the safe
action (zero wrench, or hold depth and heading); with no odom for input_timeout it commands
zero wrench. It recovers when data returns; `diagnostics` says which state it is in.
"""
import math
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

from ..core.control import DOFS, SlidingModeController
from ..core.guidance import Reference
from ..core.params import CONTROLLER
from ..core.paths import resolve_config
from ..core.scenario import controller_config
from ..core.vehicle import load_vehicle
from . import qos
from .health import ERROR, OK, WARN, Health
from . import cdr
from .messages import (BadMessage, controller_state_names, controller_state_values, nav_from_odometry_fields,
                       reference_bytes_to_ref, wrench_bytes)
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
        self.create_subscription(Odometry, "odom", self._on_odom, qos.DATA, raw=True)
        self.create_subscription(Odometry, "guidance/reference", self._on_ref, qos.DATA, raw=True)
        self.add_on_set_parameters_callback(self._on_set)
        self._cmd = b""          # the last command, serialized
        self._state_prefix = cdr.joint_state_prefix(self.p["body_frame"], controller_state_names(DOFS))
        self._odom = None        # (stamp ns, NavState, wall time)
        self._ref = None         # (stamp ns, Reference, wall time)
        self._answered = None    # stamp ns of the last odom answered
        self._last_stamp = None  # newest odom stamp seen (valid or not)
        self._synced = False     # the reference source answers each odom stamp
        self._hold = None        # the hold reference while in the safe action
        self._pending = None
        self.published = Counter()
        self.stats = {"commands": 0, "rejected_odom": 0, "rejected_reference": 0, "safe_commands": 0,
                      "zero_commands_no_odom": 0}
        self.health = Health(self, self.stats)
        self.mode_state = "waiting"
        self.create_timer(0.05, self._check_stale, clock=RosClock(clock_type=ClockType.STEADY_TIME))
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
    def _on_odom(self, data):
        try:
            fields = cdr.unpack_odometry(data)
        except cdr.CdrError as exc:
            self._reject(str(exc))
            return
        ns = fields[0]
        if ns == self._last_stamp:
            if self._answered == ns:
                self._send(self.pub_cmd, self._cmd)     # a re-sent odom: same answer
            return
        if self._last_stamp is not None and ns < self._last_stamp:
            self._reject("odometry stamp went backwards")
            return
        self._last_stamp = ns
        try:
            nav = nav_from_odometry_fields(*fields, self.p["world_frame"], self.p["body_frame"])
        except BadMessage as exc:
            self._reject(str(exc))
            self._publish(ns, ZERO, None)          # answer it, safely, so lock-step goes on
            return
        self._odom = (ns, nav, time.monotonic())
        self._try_compute()

    def _reject(self, why):
        self.health.reject("rejected_odom", "odom", why)

    def _on_ref(self, data):
        try:
            ns, ref = reference_bytes_to_ref(data)
        except BadMessage as exc:
            self.health.reject("rejected_reference", "reference", exc)
            return
        self._ref = (ns, ref, time.monotonic())
        self._try_compute()

    def _try_compute(self):
        if self._odom is None or self._answered == self._odom[0]:
            return
        o_ns, nav, _ = self._odom
        r_ns, ref, r_wall = self._ref if self._ref is not None else (None, None, None)
        if r_ns == o_ns:
            self._synced = True
        elif ref is None or self._synced or time.monotonic() - r_wall > self.p["input_timeout"]:
            if self._hold is not None:
                self._safe(o_ns, nav)      # already in the safe action: answer at once
            return      # else wait for the reference of this stamp; the stale check acts on timeout
        if self._hold is not None:
            self._hold = None
            self.get_logger().info("reference back: normal control")
        self._set_state("tracking", OK, "tracking")
        self._compute(o_ns, nav, ref)

    def _safe(self, ns, nav):
        """The safe action for odometry without a usable reference."""
        if self._hold is None:
            self.get_logger().warn(f"no usable reference for {self.p['input_timeout']} s: "
                                   f"safe action '{self.p['safe_action']}'")
            self._hold = Reference(nav.t, nav.psi, 0.0, nav.z, 0.0, 0.0, nav.x, nav.y)
        self._set_state("safe", WARN, f"no reference: safe action {self.p['safe_action']}")
        self.stats["safe_commands"] += 1
        if self.p["safe_action"] == "hold":
            self._compute(ns, nav, Reference(nav.t, self._hold.psi_d, 0.0, self._hold.z_d, 0.0, 0.0))
        else:
            self._publish(ns, ZERO, None)

    def _compute(self, ns, nav, ref):
        self._apply_pending()
        out = self.ctrl.step(nav, ref)
        tau = out.tau if all(math.isfinite(v) for v in out.tau) else ZERO   # never let a NaN out
        self._publish(ns, tau, out)

    def _publish(self, ns, tau, out):
        if self.p["extra_latency"] > 0.0:
            time.sleep(self.p["extra_latency"])
        self._cmd = wrench_bytes(tau, ns, self.p["body_frame"])
        self._answered = ns
        self.stats["commands"] += 1
        self._send(self.pub_cmd, self._cmd)
        if out is not None:
            self._send(self.pub_state, cdr.pack_joint_state(ns, self._state_prefix,
                                                            controller_state_values(out, DOFS)))

    def _send(self, pub, msg):
        pub.publish(msg)
        self.published[pub.topic_name] += 1

    def _set_state(self, state, level, message):
        if state != self.mode_state or level != self.health.level:
            self.mode_state = state
            self.health.set(level, message)

    # -- stale inputs ---------------------------------------------------------------------
    def _check_stale(self):
        if self._odom is None:
            return
        o_ns, nav, o_wall = self._odom
        if time.monotonic() - o_wall <= self.p["input_timeout"]:
            return
        if self._answered != o_ns:
            self._safe(o_ns, nav)   # odometry, but no usable reference for it
            return
        # the odometry stream has stopped: zero wrench (stamped with the last odometry)
        if self.mode_state != "no_odom":
            self.get_logger().warn(f"no odom for {self.p['input_timeout']} s: commanding zero wrench")
        self._set_state("no_odom", ERROR, "no odometry: zero wrench")
        self.stats["zero_commands_no_odom"] += 1
        self._cmd = wrench_bytes(ZERO, o_ns, self.p["body_frame"])
        self._send(self.pub_cmd, self._cmd)

    def on_exit(self):
        # after SIGINT the context is down and /rosout unusable: plain stderr
        print(f"[{self.get_name()}] stopped: {self.stats}", file=sys.stderr)


def main(args=None):
    return main_for(FsmcControllerNode, "fsmc_controller", args)
