"""The package's topics: name (relative to the vehicle's namespace unless it starts with '/'),
ROS type and the QoS their publishers offer. What mission_runner records, what the standalone
recorder can subscribe to before the first message, and the README's topic table."""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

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
