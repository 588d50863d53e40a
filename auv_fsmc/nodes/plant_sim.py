"""plant_sim: integrates the AUV model (auv_fsmc.core.plant) and publishes odometry and /clock;
with odometry noise on, also the true state on pose_gt (nav_msgs/Odometry, the same frames).
With `odometry_output: truth_only` (navigation in the loop) it publishes the true state on pose_gt
only, in odom's place below: nav_sensors samples it, nav_filter publishes odom.

Lock-step (default): publish odom for step k at sim time t_k, wait for the cmd_wrench stamped
t_k, integrate to t_{k+1}, publish /clock and the next odom. While waiting, the same odom is
re-sent every resend period (a no-op for the other nodes, which answer a repeated stamp with
their cached answer) so a late-joining or lossy peer cannot stall the run. The first step waits
for its command without limit; from the second on, after command_timeout the step is taken with
zero wrench and counted.
Real-time: a wall timer steps at dt / real_time_factor with the latest command, or zero wrench
when it is older than command_timeout.
With `actuation: thrusters` the command is `thruster_cmd` (sensor_msgs/JointState, effort = thrust
[N] per thruster of the vehicle file, by name; thruster_allocator publishes it), in place of
cmd_wrench; its zero is zero thrust. With `actuation: thrusters_and_fins` a step also needs the
`fin_cmd` with the same stamp (sensor_msgs/JointState, position = angle [rad] per fin, by name;
thruster_allocator publishes it just before thruster_cmd), in either order; if only the thrust
has come when the command times out it is applied with the fins held at their last commands
(counted as missing_fin_cmd); the zero command is zero thrust with the fins centred.
"""
import math
import time
from collections import Counter

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from ..core import frames as F
from ..core.params import PLANT
from ..core.plant import PlantDiverged
from ..core.scenario import make_plant
from ..wire import cdr, qos
from ..wire.messages import BadMessage, fill_odometry, odometry_bytes, wrench_bytes_to_tau
from .health import ERROR, OK, WARN, Health
from .inputs import Input
from .ros_params import declare_schema
from .runtime import main_for, publish, say
from .tf import TfBroadcaster
from .clock_guard import guard_clock

ZERO = (0.0,) * 6


class PlantSim(Node):
    def __init__(self, **kwargs):
        super().__init__("plant_sim", **kwargs)
        guard_clock(self)
        self.p = declare_schema(self, PLANT, kwargs.get("cli_args"))
        self.conv = F.CONVENTIONS[self.p["frame_convention"]]
        self.plant = make_plant(self.p)
        self.dt_ns = int(round(self.p["dt"] * 1e9))
        self.lockstep = self.p["time_mode"] == "lockstep"
        # odometry_output truth_only (navigation in the loop): the true state on pose_gt is the step's odometry, for
        # nav_sensors to sample; nav_filter publishes odom
        self.truth_only = self.p["odometry_output"] == "truth_only"
        self.odom_topic = "pose_gt" if self.truth_only else "odom"
        self.pub_odom = self.create_publisher(Odometry, self.odom_topic, qos.DATA)
        self.pub_clock = self.create_publisher(Clock, "/clock", qos.CLOCK)
        # the true state beside noisy odometry (any noise_* > 0; UUV Simulator's pose_gt): what a run is judged on
        self.pub_truth = (self.create_publisher(Odometry, "pose_gt", qos.DATA)
                          if self.plant.noise.active and not self.truth_only else None)
        self.thrust = self.p["actuation"] != "wrench"
        self.fin_names = [f.name for f in self.plant.fin_bank.fins] if self.plant.fin_bank else []
        if self.thrust:
            self.names = [t.name for t in self.plant.bank.thrusters]
            self._zero = (0.0,) * (len(self.names) + len(self.fin_names))
            self.inputs = [Input(self, JointState, "thruster_cmd", self._on_thrust, self.p["input_qos"], raw=False)]
            if self.fin_names:
                self._fins = {}        # stamp ns -> fin angle commands, the last few
                self._thrusts = {}     # stamp ns -> thrusts waiting for their fin_cmd
                self._fin_hold = (0.0,) * len(self.fin_names)    # the fins' last commands
                self.inputs.append(Input(self, JointState, "fin_cmd", self._on_fins, self.p["input_qos"], raw=False))
        else:
            self._zero = ZERO
            self.inputs = [Input(self, WrenchStamped, "cmd_wrench", self._on_cmd, self.p["input_qos"])]
        self.tf = TfBroadcaster(self, self.p["world_frame"], self.p["body_frame"])
        self._odom = self._clock_bytes = b""    # the current step's serialized odom and /clock (not _clock: Node's)
        self.stats = {"steps": 0, "timeouts": 0, "resends": 0, "rejected": 0, "stale_commands": 0, "missed": 0,
                      "clipped_commands": 0, "substeps": 0}
        if self.fin_names:
            self.stats["missing_fin_cmd"] = 0
        commands = ("thruster_cmd", "fin_cmd") if self.fin_names else ("thruster_cmd",) if self.thrust else ("cmd_wrench",)
        self.health = Health(self, self.stats, single_publisher=(self.odom_topic,) + commands, inputs=self.inputs)
        self.finished = False
        self.hold = False    # set by an in-process runner to delay the first step until all are matched
        self.published = Counter()
        self._waiting = False
        self._latest = None  # realtime: (tau, wall receive time, stamp)
        self._sent_at = {}   # realtime: stamp -> wall time its odom was sent (the last few)
        wall = RosClock(clock_type=ClockType.STEADY_TIME)
        self.timeout = self.p["command_timeout"]
        if self.lockstep:
            self._resend = min(0.1, self.timeout / 4.0)
            self._started = False
            self._why = ""          # what the first step waits for, as last logged
            self.create_timer(min(0.02, self._resend), self._watchdog, clock=wall)
        else:
            self.stats["reply_ms_max"] = 0.0   # slowest odom -> cmd_wrench answer seen, wall ms
            self.create_timer(self.p["dt"] / self.p["real_time_factor"], self._realtime_step, clock=wall)
            self._publish_state()
        self.get_logger().info(
            f"{self.p['model']} model, dt {self.p['dt']} s, {self.p['time_mode']}, disturbance {self.p['disturbance']}")

    @property
    def t_ns(self):
        return self.plant.k * self.dt_ns

    def _publish_state(self):
        self.health.stamp(self.t_ns)
        # once per step: the noise sequence is the core simulator's
        nav = self.plant.true_nav() if self.truth_only else self.plant.measure()
        self._odom = odometry_bytes(nav, self.t_ns, self.p["world_frame"], self.p["body_frame"], self.conv)
        self._clock_bytes = cdr.pack_clock(self.t_ns)
        if self.pub_truth is not None:      # once per step, before the odometry whose step it judges
            if publish(self, self.pub_truth, odometry_bytes(self.plant.true_nav(), self.t_ns, self.p["world_frame"],
                                                            self.p["body_frame"], self.conv)):
                self.published[self.pub_truth.topic_name] += 1
        self._send()
        if self.tf.enabled:
            self.tf.send(fill_odometry(Odometry(), nav, self.t_ns, self.p["world_frame"], self.p["body_frame"],
                                       self.conv))
        self._waiting = True
        self._wait_start = time.monotonic()
        if not self.lockstep:
            self._sent_at[self.t_ns] = self._wait_start
            if len(self._sent_at) > 8:
                del self._sent_at[min(self._sent_at)]

    def _send(self):
        self._last_send = time.monotonic()
        if not publish(self, self.pub_clock, self._clock_bytes):
            return
        publish(self, self.pub_odom, self._odom)
        self.published["/clock"] += 1
        self.published[self.pub_odom.topic_name] += 1

    def _advance(self, tau):
        """One step with the command tau: a wrench, or the thrusts (actuation: thrusters)."""
        if self.plant.t + 1e-9 >= self.p["t_max"]:
            self._waiting, self.finished = False, True
            return
        clipped = self.plant.clipped
        try:
            (self.plant.step_thrust if self.thrust else self.plant.step)(tau)
        except PlantDiverged as exc:   # never dies, never publishes NaN: it stops stepping and says why
            self._waiting, self.finished = False, True
            self.get_logger().error(f"{exc}: the plant stops")
            self.health.set(ERROR, f"integration diverged at t = {self.plant.t:g} s: stopped")
            return
        if self.plant.clipped != clipped:
            self.get_logger().warn(f"cmd_wrench {tuple(round(v, 3) for v in tau)} beyond the actuator limits "
                                   f"{self.plant.tau_max}: clipped", throttle_duration_sec=2.0)
        self.stats["clipped_commands"], self.stats["substeps"] = self.plant.clipped, self.plant.substeps
        self.stats["steps"] += 1
        self._publish_state()

    def _on_cmd(self, data):
        try:
            ns, frame, tau = wrench_bytes_to_tau(data, self.conv)
            if frame not in (self.p["body_frame"], ""):
                raise BadMessage(f"cmd_wrench frame_id {frame!r}, expected {self.p['body_frame']!r}")
        except BadMessage as exc:
            self.health.reject("rejected", "cmd_wrench", exc)
            return
        self._command(ns, tau)

    def _named(self, msg, values, expected, topic, what):
        """(stamp ns, the values in the vehicle file's order) of a JointState command that has one finite
        value per expected name, in any order, in the body frame; None (rejected, counted) otherwise."""
        try:
            names, values = list(msg.name), list(values)
            if sorted(names) != sorted(expected) or len(values) != len(names):
                raise BadMessage(f"{topic} names {names} with {len(values)} values; expected one {what} each "
                                 f"for {expected}")
            if not all(map(math.isfinite, values)):
                raise BadMessage(f"{topic} has a NaN or infinite {what}")
            if msg.header.frame_id not in (self.p["body_frame"], ""):
                raise BadMessage(f"{topic} frame_id {msg.header.frame_id!r}, expected {self.p['body_frame']!r}")
        except BadMessage as exc:
            self.health.reject("rejected", topic, exc)
            return None
        by = dict(zip(names, values))
        return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec, tuple(by[n] for n in expected)

    def _on_thrust(self, msg):
        """thruster_cmd: the thrust (effort) of every thruster, by name, finite."""
        got = self._named(msg, msg.effort, self.names, "thruster_cmd", "thrust")
        if got is None:
            return
        ns, thrusts = got
        if not self.fin_names:
            self._command(ns, thrusts)
        elif ns in self._fins or not self.lockstep:
            angles = self._fins.get(ns, self._fin_hold)
            if self.lockstep:
                self._fin_hold = angles          # what the fins hold if a later step's fin_cmd is missing
            self._command(ns, thrusts + angles)
        else:
            self._thrusts = {ns: thrusts}       # waits for its fin_cmd (or the command timeout)

    def _on_fins(self, msg):
        """fin_cmd: the angle (position) of every fin, by name, finite."""
        got = self._named(msg, msg.position, self.fin_names, "fin_cmd", "angle")
        if got is None:
            return
        ns, angles = got
        if not self.lockstep:
            self._fins[ns] = self._fin_hold = angles      # real time: the newest is what the fins hold
            if len(self._fins) > 8:
                del self._fins[min(self._fins)]
            return
        if ns < self.t_ns:                                # for a step already taken
            self.stats["stale_commands"] += 1
            return
        # kept until their step comes; past 8, the ones furthest ahead go first, so a run of
        # future-stamped fin_cmd (a replayed bag, a hostile publisher) never evicts this step's
        for old in [k for k in self._fins if k < self.t_ns]:
            del self._fins[old]
        self._fins[ns] = angles
        while len(self._fins) > 8:
            del self._fins[max(self._fins)]
        thrusts = self._thrusts.pop(ns, None)
        if thrusts is not None:
            self._fin_hold = angles
            self._command(ns, thrusts + angles)

    def _command(self, ns, tau):
        """A command stamped ns (a wrench or the thrusts): applied in lock-step to its step."""
        if not self.lockstep:
            now = time.monotonic()
            self._latest = (tau, now, ns)
            sent = self._sent_at.get(ns)
            if sent is not None:
                self.stats["reply_ms_max"] = max(self.stats["reply_ms_max"], round((now - sent) * 1e3, 3))
            return
        if self._waiting and ns == self.t_ns:
            self._waiting = False
            if self.health.level != OK:
                self.health.set(OK, "stepping")
            self._advance(tau)
        else:
            self.stats["stale_commands"] += 1

    def _watchdog(self):
        if self.finished:
            return
        if not self._started:
            if self.hold or self.pub_odom.get_subscription_count() < self.p["min_subscribers"]:
                return
            self._started = True
            self._publish_state()
            return
        if not self._waiting:
            return
        now = time.monotonic()
        # lock-step: the first step waits for its command however long that takes (a controller started after the
        # plant, or a loop whose three nodes are discovered late on a busy machine, has never answered, so it cannot
        # time out); its odometry is sent again meanwhile, and a wait longer than command_timeout is reported (a
        # shorter one is discovery, and reporting it would make the record depend on the machine's load).
        # From the second step on, command_timeout applies.
        if not self.stats["steps"]:
            if now - self._wait_start > self.timeout:
                silent = [i.topic for i in self.inputs if i.sub.get_publisher_count() == 0]
                why = (f"waiting for a publisher on {', '.join(silent)}" if silent
                       else f"waiting for the first command on {', '.join(i.topic for i in self.inputs)}")
                if self.health.level != WARN or self.health.message != why:
                    self.health.set(WARN, why)
                if why != self._why:
                    self._why = why
                    self.get_logger().info(f"lock-step: {why} before the first step")
            if now - self._last_send > self._resend:
                self.stats["resends"] += 1
                self._send()
            return
        if now - self._wait_start > self.timeout:
            if self.fin_names and self.t_ns in self._thrusts:     # the thrust came, its fin_cmd did not
                self.stats["missing_fin_cmd"] += 1
                self._command(self.t_ns, self._thrusts.pop(self.t_ns) + self._fin_hold)
                return
            self.stats["timeouts"] += 1
            self.get_logger().warn(f"no cmd_wrench for t = {self.plant.t:.2f} s within {self.timeout} s: "
                                   "zero wrench applied", throttle_duration_sec=2.0)
            self.health.set(WARN, "commands time out: zero wrench")
            self._waiting = False
            self._advance(self._zero)
        elif now - self._last_send > self._resend:
            self.stats["resends"] += 1
            self._send()

    def _realtime_step(self):
        if self.finished:
            return
        tau = self._zero
        if self._latest is not None and time.monotonic() - self._latest[1] <= self.timeout:
            tau = self._latest[0]
            if self._latest[2] < self.t_ns:
                self.stats["missed"] += 1      # the answer to the last odometry has not come yet
        else:
            self.stats["timeouts"] += 1
            self.stats["missed"] += 1
        self._advance(tau)

    def on_exit(self):
        # after SIGINT the context is down and /rosout unusable: plain stderr
        say(f"[{self.get_name()}] stopped at t = {self.plant.t:.1f} s: {self.stats}")


def main(args=None):
    return main_for(PlantSim, "plant_sim", args)
