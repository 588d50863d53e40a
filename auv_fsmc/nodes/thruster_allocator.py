"""thruster_allocator: cmd_wrench -> one thrust command per thruster (core/thrusters.py).

Subscribes `cmd_wrench` (geometry_msgs/WrenchStamped, FLU); for each publishes, with the
wrench's stamp, `cmd_wrench_achieved` (WrenchStamped, FLU: the wrench B f the thrust commands
make, so the controller's user and the report see the allocation error) and then
`thruster_cmd` (sensor_msgs/JointState: `name` the vehicle file's thruster names, `effort` the
thrust commands [N], `velocity` the propeller speeds n [rad/s] with k_n n|n| = thrust when every
thruster has its k_n in the vehicle file, else empty; position empty). A wrench with a NaN, or in another frame, is
rejected and counted; no command is sent for it (plant_sim's command timeout then applies).
With `actuation: thrusters_and_fins` it also allocates to the vehicle file's fins, whose moment per
radian L u|u| needs the speed through the water: it subscribes `odom` and uses the body speed u
of the odometry with the wrench's stamp (a wrench that comes before its odometry waits for it;
one whose odometry is gone, newer ones having come, takes the newest, counted as older_odom);
and it publishes, before thruster_cmd, `fin_cmd` (sensor_msgs/JointState: `name` the fin names,
`position` the angle commands [rad], positive as in the vehicle file's fin normals; velocity and
effort empty).
A real vehicle's thruster and fin drivers subscribe thruster_cmd and fin_cmd in place of plant_sim.
"""
from collections import Counter

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import JointState

from ..core import frames as F
from ..core.params import ALLOCATOR
from ..core.scenario import make_allocator
from ..wire import qos
from ..wire.messages import BadMessage, ns_to_stamp, odometry_bytes_to_nav, wrench_bytes, wrench_bytes_to_tau
from .health import Health
from .inputs import Input
from .ros_params import declare_schema
from .runtime import main_for, publish
from .clock_guard import guard_clock


class ThrusterAllocatorNode(Node):
    def __init__(self, **kwargs):
        super().__init__("thruster_allocator", **kwargs)
        guard_clock(self)
        self.p = declare_schema(self, ALLOCATOR, kwargs.get("cli_args"))
        self.conv = F.CONVENTIONS[self.p["frame_convention"]]
        self.alloc = make_allocator(self.p)
        self.names = [t.name for t in self.alloc.thrusters]
        self.fin_names = [f.name for f in self.alloc.fins]
        self.with_speed = all(t.k_n > 0.0 for t in self.alloc.thrusters)
        self.pub_achieved = self.create_publisher(WrenchStamped, "cmd_wrench_achieved", qos.DATA)
        self.pub_thrust = self.create_publisher(JointState, "thruster_cmd", qos.DATA)
        self.inputs = [Input(self, WrenchStamped, "cmd_wrench", self._on_cmd, self.p["input_qos"])]
        self.stats = {"allocations": 0, "saturated": 0, "rejected": 0}
        if self.fin_names:
            self.pub_fins = self.create_publisher(JointState, "fin_cmd", qos.DATA)
            self.inputs.append(Input(self, Odometry, "odom", self._on_odom, self.p["input_qos"]))
            self._speeds = {}          # odometry stamp ns -> body speed u [m/s], the last few
            self._pending = None       # (ns, tau) of a wrench waiting for its odometry
            self.stats.update(rejected_odom=0, older_odom=0)
        self.health = Health(self, self.stats, single_publisher=("cmd_wrench",), inputs=self.inputs)
        self.published = Counter()
        self.get_logger().info(f"{len(self.names)} thrusters: {', '.join(self.names)}")

    def _on_cmd(self, data):
        body = self.p["body_frame"]
        try:
            ns, frame, tau = wrench_bytes_to_tau(data, self.conv)
            if frame not in (body, ""):
                raise BadMessage(f"cmd_wrench frame_id {frame!r}, expected {body!r}")
        except BadMessage as exc:
            self.health.reject("rejected", "cmd_wrench", exc)
            return
        self.health.stamp(ns)
        if not self.fin_names:
            self._allocate(ns, tau, 0.0)
        elif ns in self._speeds:
            self._allocate(ns, tau, self._speeds[ns])
        elif self._speeds and max(self._speeds) > ns:     # its own odometry is gone: the newest there is
            self.stats["older_odom"] += 1
            self._allocate(ns, tau, self._speeds[max(self._speeds)])
        else:
            self._pending = (ns, tau)

    def _on_odom(self, data):
        try:
            ns, nav = odometry_bytes_to_nav(data, conv=self.conv)
        except BadMessage as exc:
            self.health.reject("rejected_odom", "odom", exc)
            return
        self._speeds[ns] = nav.u
        if len(self._speeds) > 8:
            del self._speeds[min(self._speeds)]
        if self._pending is not None and ns >= self._pending[0]:
            (p_ns, tau), self._pending = self._pending, None
            self._allocate(p_ns, tau, self._speeds.get(p_ns, nav.u))

    def _allocate(self, ns, tau, u):
        cmd, made = self.alloc.allocate(tau, u)
        m = len(self.names)
        f = cmd[:m]
        self.stats["allocations"] += 1
        self.stats["saturated"] = self.alloc.saturated
        if self.fin_names:
            fins = JointState(name=self.fin_names, position=[float(v) for v in cmd[m:]])
            ns_to_stamp(ns, fins.header.stamp)
            fins.header.frame_id = self.p["body_frame"]
            if publish(self, self.pub_fins, fins):
                self.published[self.pub_fins.topic_name] += 1
        body = self.p["body_frame"]
        msg = JointState(name=self.names, effort=[float(v) for v in f])
        if self.with_speed:
            msg.velocity = [t.propeller_speed(float(v)) for t, v in zip(self.alloc.thrusters, f)]
        ns_to_stamp(ns, msg.header.stamp)
        msg.header.frame_id = body
        for pub, m in ((self.pub_achieved, wrench_bytes(tuple(float(v) for v in made), ns, body, self.conv)),
                       (self.pub_thrust, msg)):
            if publish(self, pub, m):
                self.published[pub.topic_name] += 1


def main(args=None):
    return main_for(ThrusterAllocatorNode, "thruster_allocator", args)
