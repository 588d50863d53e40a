"""thruster_allocator: cmd_wrench -> one thrust command per thruster (core/thrusters.py).

Subscribes `cmd_wrench` (geometry_msgs/WrenchStamped, FLU); for each publishes, with the
wrench's stamp, `cmd_wrench_achieved` (WrenchStamped, FLU: the wrench B f the thrust commands
make, so the controller's user and the report see the allocation error) and then
`thruster_cmd` (sensor_msgs/JointState: `name` the vehicle file's thruster names, `effort` the
thrust commands [N], `velocity` the propeller speeds n [rad/s] with k_n n|n| = thrust when every
thruster has its k_n in the vehicle file, else empty; position empty). A wrench with a NaN, or in another frame, is
rejected and counted; no command is sent for it (plant_sim's command timeout then applies).
A real vehicle's thruster driver subscribes thruster_cmd in place of plant_sim.
"""
from collections import Counter

from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node
from sensor_msgs.msg import JointState

from ..core.params import ALLOCATOR
from ..core.scenario import make_allocator
from ..wire import qos
from ..wire.messages import BadMessage, ns_to_stamp, wrench_bytes, wrench_bytes_to_tau
from .health import Health
from .ros_params import declare_schema
from .runtime import main_for, publish


class ThrusterAllocatorNode(Node):
    def __init__(self, **kwargs):
        super().__init__("thruster_allocator", **kwargs)
        self.p = declare_schema(self, ALLOCATOR, kwargs.get("cli_args"))
        self.alloc = make_allocator(self.p)
        self.names = [t.name for t in self.alloc.thrusters]
        self.with_speed = all(t.k_n > 0.0 for t in self.alloc.thrusters)
        self.pub_achieved = self.create_publisher(WrenchStamped, "cmd_wrench_achieved", qos.DATA)
        self.pub_thrust = self.create_publisher(JointState, "thruster_cmd", qos.DATA)
        self.create_subscription(WrenchStamped, "cmd_wrench", self._on_cmd, qos.DATA, raw=True)
        self.stats = {"allocations": 0, "saturated": 0, "rejected": 0}
        self.health = Health(self, self.stats)
        self.published = Counter()
        self.get_logger().info(f"{len(self.names)} thrusters: {', '.join(self.names)}")

    def _on_cmd(self, data):
        body = self.p["body_frame"]
        try:
            ns, frame, tau = wrench_bytes_to_tau(data)
            if frame not in (body, ""):
                raise BadMessage(f"cmd_wrench frame_id {frame!r}, expected {body!r}")
        except BadMessage as exc:
            self.health.reject("rejected", "cmd_wrench", exc)
            return
        f, made = self.alloc.allocate(tau)
        self.stats["allocations"] += 1
        self.stats["saturated"] = self.alloc.saturated
        msg = JointState(name=self.names, effort=[float(v) for v in f])
        if self.with_speed:
            msg.velocity = [t.propeller_speed(float(v)) for t, v in zip(self.alloc.thrusters, f)]
        ns_to_stamp(ns, msg.header.stamp)
        msg.header.frame_id = body
        for pub, m in ((self.pub_achieved, wrench_bytes(tuple(float(v) for v in made), ns, body)),
                       (self.pub_thrust, msg)):
            if publish(self, pub, m):
                self.published[pub.topic_name] += 1


def main(args=None):
    return main_for(ThrusterAllocatorNode, "thruster_allocator", args)
