"""fsmc_controller: SMC / FSMC (auv_fsmc.core.control) between odom + reference and cmd_wrench.

A command is computed when the odom for t_k and the reference stamped t_k are both held
(lock-step, whichever arrives last triggers it); once the guidance has sent its accelerations
(guidance/accel, the feed-forward x_d'' of eq. 13) the accelerations stamped t_k are waited
for too. A reference source that sends none is used with zero feed-forward; an unusable or
missing acceleration message (a NaN, or none within input_timeout) gives that step zero
feed-forward, counted. A reference that does not come stamped
per odom (a hand-made set-point, another planner) is used as the latest set-point while it
is younger than input_timeout. A repeated odom stamp is answered with the cached command.

Faults: an odom with NaN/inf, impossible magnitudes, a non-unit quaternion or wrong frames is
rejected, counted and answered with zero wrench (so a lock-step plant does not stall); its stamp
is never used. Stamps go through core.stamps.StampGate (backwards or far-future stamps are
rejected without locking the node out). The operating mode is core.modes.Mode, changed only by
the transition table there: with odom but no usable reference for input_timeout the node gives
the safe action (zero wrench, or hold depth and heading); with no odom for input_timeout it
commands zero wrench. It recovers when data returns; `diagnostics` says which mode it is in.

The timeouts run on the node's clock: sim time with use_sim_time (lock-step: a step that takes
long on a loaded machine changes nothing, only the loop's own progress counts), the steady
clock without it (real time on a vehicle).
"""
import time
from collections import Counter

from geometry_msgs.msg import AccelStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rclpy.node import Node
from sensor_msgs.msg import JointState

from ..core import frames as F
from ..core import kernels
from ..core.control import NonFiniteLaw, SlidingModeController
from ..core.guidance import Reference
from ..core.modes import Event, Mode, next_mode
from ..core.params import CONTROLLER
from ..core.paths import resolve_config
from ..core.scenario import controller_config
from ..core.stamps import Stamp, StampGate
from ..core.vehicle import load_vehicle
from ..wire import cdr, qos
from ..wire.messages import (
    BadMessage,
    accel_bytes_to_ff,
    controller_state_names,
    controller_state_values,
    nav_from_odometry_fields,
    reference_bytes_to_ref,
    with_feedforward,
    wrench_bytes,
)
from .health import ERROR, OK, WARN, Health
from .inputs import Input
from .ros_params import check_update, declare_schema
from .runtime import main_for, publish, say
from .clock_guard import guard_clock

ZERO = (0.0,) * 6


class FsmcControllerNode(Node):
    def __init__(self, **kwargs):
        super().__init__("fsmc_controller", **kwargs)
        guard_clock(self)
        self.p = declare_schema(self, CONTROLLER, kwargs.get("cli_args"))
        self.conv = F.CONVENTIONS[self.p["frame_convention"]]
        self.vehicle = load_vehicle(resolve_config(self.p["vehicle_file"]))
        # CPython, or with AUV_FSMC_KERNELS=numba one compiled call per message (core/control.py's FlatControlStep),
        # bit for bit the same commands (kernels.message_name)
        self.ctrl = SlidingModeController(controller_config(self.p, self.vehicle), binding=kernels.message_name())
        self.pub_cmd = self.create_publisher(WrenchStamped, "cmd_wrench", qos.DATA)
        self.pub_state = self.create_publisher(JointState, "controller/state", qos.DATA)
        q = self.p["input_qos"]
        self.inputs = [Input(self, Odometry, "odom", self._on_odom, q),
                       Input(self, Odometry, "guidance/reference", self._on_ref, q),
                       Input(self, AccelStamped, "guidance/accel", self._on_accel, q)]
        self.add_on_set_parameters_callback(self._on_set)
        self._cmd = b""          # the last command, serialized
        self._state_prefix = cdr.joint_state_prefix(self.p["body_frame"], controller_state_names(self.ctrl.dofs))
        self.gate = StampGate(self.p["max_stamp_jump"])
        self._sim_time = self.get_parameter("use_sim_time").value
        self._odom = None        # (stamp ns, NavState, receive time [s] on _now's clock) of the newest valid odometry
        self._ref = None         # (stamp ns, Reference, receive time)
        self._acc = None         # (stamp ns, (r_dot_d, z_ddot_d, u_dot_d) or None if unusable)
        self._acc_seen = False   # the reference source sends accelerations: wait for them
        self._answered = None    # stamp ns of the last odom answered
        self._waiting_since = 0.0    # time (_now) since which odometry waits for a usable reference
        self._synced = False     # the reference source answers each odom stamp
        self._hold = None        # the hold reference while in the safe action
        self._pending = None
        self.published = Counter()
        self.stats = {"mode": Mode.WAITING.value, "commands": 0, "rejected_odom": 0, "rejected_reference": 0,
                      "safe_commands": 0, "zero_commands_no_odom": 0, "non_finite_law": 0, "stamp_resyncs": 0,
                      "rejected_accel": 0, "missing_accel": 0}
        self.health = Health(self, self.stats, single_publisher=("odom", "guidance/reference", "guidance/accel"),
                             inputs=self.inputs)
        self.mode = Mode.WAITING
        self.create_timer(0.05, self._check_stale, clock=RosClock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f"mode {self.p['mode']}")

    def _now(self):
        """Seconds on the clock the timeouts run on: the node's (sim) clock with use_sim_time once a
        /clock has come, else the steady clock (use_sim_time with nobody publishing /clock must not
        switch the watchdogs off)."""
        if self._sim_time:
            ns = self.get_clock().now().nanoseconds
            if ns > 0:
                return ns * 1e-9
        return time.monotonic()

    @property
    def mode_state(self):
        """The operating mode's name (core.modes.Mode)."""
        return self.mode.value

    def _event(self, event, level, message):
        """Feed an event to the mode table; report the new mode on diagnostics when it changes."""
        new = next_mode(self.mode, event)
        if new is not self.mode or level != self.health.level:
            if new is not self.mode:
                self.get_logger().info(f"{self.mode.value} -> {new.value}: {event.value}")
            self.mode = new
            self.stats["mode"] = new.value
            self.health.set(level, message)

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
        verdict = self.gate.classify(ns, time.monotonic())
        self.stats["stamp_resyncs"] = self.gate.resyncs
        if verdict is Stamp.REPEAT:
            if self._answered == ns:
                self._send(self.pub_cmd, self._cmd)     # a re-sent odom: same answer
            return
        if verdict is not Stamp.NEW:
            self._reject(f"odometry {verdict.value} ({ns * 1e-9:.3f} s after {self.gate.last * 1e-9:.3f} s)")
            return
        try:
            nav = nav_from_odometry_fields(*fields, self.p["world_frame"], self.p["body_frame"], conv=self.conv)
        except BadMessage as exc:
            self._reject(str(exc))       # its stamp is not used: the time base stays
            self._publish(ns, ZERO, None)          # answer it, safely, so lock-step goes on
            return
        self.gate.accept(ns)
        self.health.stamp(ns)
        now = self._now()
        if self._odom is None or self._answered == self._odom[0]:
            self._waiting_since = now      # else still waiting since an earlier unanswered odometry
        self._odom = (ns, nav, now)
        self._try_compute()

    def _reject(self, why):
        self.health.reject("rejected_odom", "odom", why)

    def _on_ref(self, data):
        try:
            ns, ref = reference_bytes_to_ref(data, self.conv)
        except BadMessage as exc:
            self.health.reject("rejected_reference", "reference", exc)
            return
        prev = self._ref
        self._ref = (ns, ref, self._now())
        if self.mode is Mode.SAFE and self._odom is not None and (
                prev is None or ns > prev[0] or ns >= self._odom[0]):
            # the reference source answers again (a stamp newer than any before; a repeated one is a stale
            # set-point): track from the next odometry on (this one has its answer), which waits for its own
            # reference, so lock-step goes at the guidance's pace again. How far behind the latest odometry it
            # is does not count: in lock-step the safe action answers each odometry at once, so a guidance
            # restarted on a busy machine falls further behind the faster the loop runs (bounded by
            # input_timeout, it never caught up beside two CPU hogs in a CI run)
            self._hold = None
            self._event(Event.REFERENCE_BACK, OK, "reference back: tracking")
        self._try_compute()

    def _on_accel(self, data):
        try:
            ns, ff = accel_bytes_to_ff(data, self.conv)
        except BadMessage as exc:
            self.health.reject("rejected_accel", "reference acceleration", exc)
            ns, ff = getattr(exc, "stamp_ns", None), None
            if ns is None:
                return
        self._acc_seen = True
        self._acc = (ns, ff)
        self._try_compute()

    def _with_accel(self, r_ns, ref, give_up=False):
        """ref with the accelerations stamped r_ns; None to wait for them (unless give_up)."""
        if self._acc is not None and self._acc[0] == r_ns:
            return ref if self._acc[1] is None else with_feedforward(ref, self._acc[1])
        if not self._acc_seen:
            return ref
        if give_up:
            self.stats["missing_accel"] += 1
            return ref
        return None

    def _usable_reference(self, o_ns, give_up=False):
        """The reference to use for odometry stamped o_ns, or None to wait for it."""
        if self._ref is None:
            return None
        r_ns, ref, r_at = self._ref
        if r_ns == o_ns:
            self._synced = True
            return self._with_accel(r_ns, ref, give_up)
        if not self._synced and self._now() - r_at <= self.p["input_timeout"]:
            # a set-point source that does not answer per odometry
            return self._with_accel(r_ns, ref, give_up=True)
        return None

    def _try_compute(self):
        if self._odom is None or self._answered == self._odom[0]:
            return
        o_ns, nav, _ = self._odom
        ref = self._usable_reference(o_ns)
        if ref is not None:
            self._event(Event.REFERENCE_USED, OK, "tracking")
            self._compute(o_ns, nav, ref)
        elif self.mode is Mode.SAFE:
            self._safe(o_ns, nav)      # already in the safe action: answer at once
        # else wait for the reference of this stamp; _check_stale acts after input_timeout

    def _safe(self, ns, nav):
        """The safe action for odometry without a usable reference."""
        if self.mode is not Mode.SAFE:
            self.get_logger().warn(f"no usable reference for {self.p['input_timeout']} s: "
                                   f"safe action '{self.p['safe_action']}'")
            self._hold = Reference(nav.t, nav.psi, 0.0, nav.z, 0.0, 0.0, nav.x, nav.y)
            self._event(Event.REFERENCE_MISSING, WARN, f"no reference: safe action {self.p['safe_action']}")
        self.stats["safe_commands"] += 1
        if self.p["safe_action"] == "hold":
            self._compute(ns, nav, Reference(nav.t, self._hold.psi_d, 0.0, self._hold.z_d, 0.0, 0.0))
        else:
            self._publish(ns, ZERO, None)

    def _compute(self, ns, nav, ref):
        self._apply_pending()
        try:
            out = self.ctrl.step(nav, ref)
        except NonFiniteLaw as exc:     # the controller's state is unchanged; never let a NaN out
            self.health.reject("non_finite_law", "control law output", f"{exc}: zero wrench")
            self._publish(ns, ZERO, None)
            return
        self._publish(ns, out.tau, out)

    def _publish(self, ns, tau, out):
        if self.p["extra_latency"] > 0.0:
            time.sleep(self.p["extra_latency"])
        self._cmd = wrench_bytes(tau, ns, self.p["body_frame"], self.conv)
        self._answered = ns
        self.stats["commands"] += 1
        self._send(self.pub_cmd, self._cmd)
        if out is not None:
            self._send(self.pub_state, cdr.pack_joint_state(ns, self._state_prefix,
                                                            controller_state_values(out, self.ctrl.dofs)))

    def _send(self, pub, msg):
        if publish(self, pub, msg):
            self.published[pub.topic_name] += 1

    # -- stale inputs ---------------------------------------------------------------------
    def _check_stale(self):
        if self._odom is None:
            return
        o_ns, nav, o_at = self._odom
        now, timeout = self._now(), self.p["input_timeout"]
        if self._answered != o_ns and now - self._waiting_since > timeout:
            ref = self._usable_reference(o_ns, give_up=True)
            if ref is not None:     # the reference came, its accelerations did not: zero feed-forward
                self._compute(o_ns, nav, ref)
            else:
                self._safe(o_ns, nav)   # odometry keeps coming (or not), but no usable reference for it
            return
        if now - o_at <= timeout:
            return
        # the odometry stream has stopped: zero wrench (stamped with the last odometry)
        if self.mode is not Mode.NO_ODOM:
            self.get_logger().warn(f"no odom for {timeout} s: commanding zero wrench")
        self._event(Event.ODOM_STALE, ERROR, "no odometry: zero wrench")
        self.stats["zero_commands_no_odom"] += 1
        self._cmd = wrench_bytes(ZERO, o_ns, self.p["body_frame"], self.conv)
        self._send(self.pub_cmd, self._cmd)

    def on_exit(self):
        # after SIGINT the context is down and /rosout unusable: plain stderr
        say(f"[{self.get_name()}] stopped: {self.stats}")


def main(args=None):
    return main_for(FsmcControllerNode, "fsmc_controller", args)
