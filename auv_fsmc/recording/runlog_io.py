"""A recorded run (MCAP) -> the core's RunLog / SimResult, through the same message
translation the nodes use."""
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

from ..core.runlog import RunLog
from ..nodes.messages import BadMessage, odometry_to_nav, reference_from_msg, stamp_to_ns, wrench_to_tau
from .reader import BagReadError

ROLES = {  # topic suffix -> (message class, how it enters the RunLog)
    "odom": (Odometry, lambda L, k, m: L.add_nav(k, odometry_to_nav(m))),
    "guidance/reference": (Odometry, lambda L, k, m: L.add_ref(k, reference_from_msg(m))),
    "guidance/status": (JointState, lambda L, k, m: L.add_status(k, m.position)),
    "cmd_wrench": (WrenchStamped, lambda L, k, m: L.add_tau(k, wrench_to_tau(m))),
    "controller/state": (JointState, lambda L, k, m: L.add_state(k, m.position)),
}


def runlog_from_bag(bag, namespace=None, progress=None):
    """RunLog of the vehicle under `namespace` (default: the only one in the bag)."""
    log = RunLog()
    topics = {}
    for suffix, (cls, add) in ROLES.items():
        t = bag.find_topic(suffix, namespace)
        if t is None:
            raise BagReadError(f"{bag.path}: no {suffix} topic: not a run of the three nodes")
        topics[t] = (cls, add)
    msgs = [m for m in bag.messages if m.topic in topics]
    it = progress(msgs) if progress else msgs
    for m in it:
        cls, add = topics[m.topic]
        try:
            msg = deserialize_message(m.data, cls)
        except Exception as exc:  # the rmw raises a generic error on bad CDR
            raise BagReadError(f"{bag.path}: a {m.topic} message does not decode as {cls.__name__} ({exc})") from None
        try:
            add(log, stamp_to_ns(msg.header.stamp), msg)
        except BadMessage:
            pass  # rejected by the nodes as well
    return log
