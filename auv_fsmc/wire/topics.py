"""The package's topics, each once: name (relative to the vehicle's namespace unless it starts
with '/'), ROS type and the QoS their publishers offer (what mission_runner records, what the
standalone recorder can subscribe to before the first message, the README's topic table), and
RUNLOG: the topics a core RunLog is fed from and how (the live run recorder and the bag reader)."""
from geometry_msgs.msg import AccelStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from . import messages as M
from . import qos

# /rosout as rclpy offers it: reliable, transient-local, depth 1000 (rcl's default rosout QoS)
ROSOUT = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.TRANSIENT_LOCAL)
# /parameter_events and diagnostics: rclpy's defaults (reliable, volatile)
EVENTS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.VOLATILE)
DIAGNOSTICS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)

TOPICS = {
    "odom": ("nav_msgs/msg/Odometry", qos.DATA),
    "guidance/reference": ("nav_msgs/msg/Odometry", qos.DATA),
    "guidance/accel": ("geometry_msgs/msg/AccelStamped", qos.DATA),
    "guidance/status": ("sensor_msgs/msg/JointState", qos.DATA),
    "guidance/path": ("nav_msgs/msg/Path", qos.LATCHED),
    "guidance/waypoints": ("visualization_msgs/msg/MarkerArray", qos.LATCHED),
    "cmd_wrench": ("geometry_msgs/msg/WrenchStamped", qos.DATA),
    "controller/state": ("sensor_msgs/msg/JointState", qos.DATA),
    "diagnostics": ("diagnostic_msgs/msg/DiagnosticArray", DIAGNOSTICS),
    "/clock": ("rosgraph_msgs/msg/Clock", qos.CLOCK),
    "/rosout": ("rcl_interfaces/msg/Log", ROSOUT),
    "/parameter_events": ("rcl_interfaces/msg/ParameterEvent", EVENTS),
}


def known(name):
    """(type, offered QoS) of one of the package's topics, given relative or absolute; else None."""
    key = name.lstrip("/")
    for t, spec in TOPICS.items():
        if t.lstrip("/") == key or key.endswith("/" + t.lstrip("/")):
            return spec
    return None


# topic -> (message class, how a message enters a RunLog L under its stamp k); the translation is
# the nodes' own (wire/messages.py), so a run's log means the same live and from a bag
RUNLOG = {
    "odom": (Odometry, lambda L, k, m: L.add_nav(k, M.odometry_to_nav(m))),
    "guidance/reference": (Odometry, lambda L, k, m: L.add_ref(k, M.reference_from_msg(m))),
    "guidance/status": (JointState, lambda L, k, m: L.add_status(k, m.position)),
    "cmd_wrench": (WrenchStamped, lambda L, k, m: L.add_tau(k, M.wrench_to_tau(m))),
    "controller/state": (JointState, lambda L, k, m: L.add_state(k, m.position)),
    "guidance/accel": (AccelStamped, lambda L, k, m: L.add_accel(k, M.feedforward_used(m))),
}
RUNLOG_OPTIONAL = ("guidance/accel",)      # a guidance that hands no feed-forward publishes none
