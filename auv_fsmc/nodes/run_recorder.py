"""A node that follows a run's topics and feeds them, translated, into a core RunLog."""
from geometry_msgs.msg import AccelStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import JointState

from ..core.runlog import RunLog
from . import qos
from .messages import BadMessage, feedforward_used, odometry_to_nav, reference_from_msg, stamp_to_ns, wrench_to_tau

DEPTH = 1000


def _keep(fn):
    def cb(msg):
        try:
            fn(stamp_to_ns(msg.header.stamp), msg)
        except BadMessage:
            pass
    return cb


class RunRecorder(Node):
    def __init__(self, max_points=None, **kwargs):
        super().__init__("run_recorder", **kwargs)
        self.log = RunLog(max_points=max_points, accelerations=True)   # the package's guidance hands them
        q = qos.DATA
        q = type(q)(history=q.history, depth=DEPTH, reliability=q.reliability, durability=q.durability)
        L = self.log
        self.create_subscription(Odometry, "odom", _keep(lambda k, m: L.add_nav(k, odometry_to_nav(m))), q)
        self.create_subscription(Odometry, "guidance/reference",
                                 _keep(lambda k, m: L.add_ref(k, reference_from_msg(m))), q)
        self.create_subscription(AccelStamped, "guidance/accel",
                                 _keep(lambda k, m: L.add_accel(k, feedforward_used(m))), q)
        self.create_subscription(JointState, "guidance/status", _keep(lambda k, m: L.add_status(k, m.position)), q)
        self.create_subscription(WrenchStamped, "cmd_wrench", _keep(lambda k, m: L.add_tau(k, wrench_to_tau(m))), q)
        self.create_subscription(JointState, "controller/state", _keep(lambda k, m: L.add_state(k, m.position)), q)
