"""A recorded run (MCAP) -> the core's RunLog, through the same translation of the serialized
messages that the nodes and the live run recorder use (wire/topics.py RUNLOG), streamed: a bag
of any length is read in bounded memory."""
from rclpy.serialization import deserialize_message

from ..core import frames as F
from ..core.control import EFFORT_COLUMNS
from ..core.mission_judge import route_of_params
from ..core.runlog import RowStore, RunLog
from ..wire import cdr
from ..wire.messages import BadMessage, wrench_bytes_to_tau
from ..wire.topics import RUNLOG as ROLES
from ..wire.topics import RUNLOG_OPTIONAL as OPTIONAL
from .reader import BagReadError, BagStream, topic_is

LATE_TOLERANCE_NS = 1_000_000_000   # the answers to one odometry agree in stamp; 1 s of slack
FIRST_TARGET = 2                    # the first leg's target waypoint (1-based), what a run starts with


class LateStart(BagReadError):
    """The recording lacks the start of the run: metrics of it would be silently wrong."""


ACTUATOR_TOPICS = ("thruster_cmd", "fin_cmd", "cmd_wrench_achieved")
ROUTE_TOPICS = ("guidance/path", "guidance/waypoints")     # the route and its spheres, where no params say them


def _role_of(topic, namespace):
    return next((suffix for suffix in (*ROLES, *ACTUATOR_TOPICS, *ROUTE_TOPICS) if topic_is(topic, suffix, namespace)),
                None)


class _RouteFromTopics:
    """The route of a bag without stored parameters (a foreign writer's, a re-laid one): the waypoints of the
    first guidance/path (its world frame in the wire convention, ENU unless the params said otherwise) and the
    sphere's radius of guidance/waypoints (scale = 2 R); set on the log once both have come before its first
    step."""

    def __init__(self, log):
        self.log, self.wps, self.R, self.done = log, None, None, False

    def add(self, role, data):
        from nav_msgs.msg import Path
        from visualization_msgs.msg import MarkerArray
        try:
            if role == "guidance/path" and self.wps is None:
                msg = deserialize_message(data, Path)
                self.wps = [F.ENU_FLU.world(p.pose.position.x, p.pose.position.y, p.pose.position.z)
                            for p in msg.poses]
            elif role == "guidance/waypoints" and self.R is None:
                msg = deserialize_message(data, MarkerArray)
                if msg.markers:
                    self.R = 0.5 * msg.markers[0].scale.x
        except Exception:            # a message that does not decode leaves the route unknown, as without it
            return
        if self.wps is not None and self.R is not None and not self.done:
            self.done = True
            route = route_of_params({"waypoints": [c for w in self.wps for c in w], "acceptance_radius": self.R})
            if route is not None and not len(self.log):
                self.log.set_route(*route)


class ActuatorLog:
    """thruster_cmd, fin_cmd and cmd_wrench_achieved of a run (actuation: thrusters, thrusters_and_fins),
    at most max_points rows of each kept (evenly spaced), keyed by stamp: what the report plots beside
    cmd_wrench."""

    def __init__(self, max_points=None):
        self.max_points = max_points
        self.names = self.fin_names = None
        self.thrust = self.fins = self.achieved = None      # RowStores: (stamp s, values...)

    def add(self, role, data):
        if role == "fin_cmd":
            ns, _, names, angle = cdr.unpack_joint_state(data)
            if self.fin_names is None:
                self.fin_names = names
                self.fins = RowStore(1 + len(names), self.max_points)
            if names == self.fin_names and len(angle) == len(names):
                self.fins.add([(ns * 1e-9, *angle)])
        elif role == "thruster_cmd":
            ns, _, names, effort = cdr.unpack_joint_state(data, effort=True)
            if self.names is None:
                self.names = names
                self.thrust = RowStore(1 + len(names), self.max_points)
            if names == self.names and len(effort) == len(names):
                self.thrust.add([(ns * 1e-9, *effort)])
        else:
            ns, _, tau = wrench_bytes_to_tau(data)
            if self.achieved is None:
                self.achieved = RowStore(7, self.max_points)
            self.achieved.add([(ns * 1e-9, *tau)])

    def __bool__(self):
        return self.thrust is not None or self.achieved is not None


def _effort_columns(bag):
    """The surge, depth and heading commands' cmd_wrench columns of the recorded controller (its stored
    depth_control; X, Z, N for a bag without stored parameters)."""
    params = bag.params() if hasattr(bag, "params") else None
    ctrl = (params or {}).get("fsmc_controller") or {}
    return EFFORT_COLUMNS.get(ctrl.get("depth_control", "heave"), EFFORT_COLUMNS["heave"])


def _route(bag):
    """The route of the recorded guidance's stored parameters (None without them)."""
    try:
        params = bag.params() if hasattr(bag, "params") else None
    except BagReadError:
        return None
    return route_of_params((params or {}).get("los_guidance") or {})


def runlog_from_bag(bag, namespace=None, progress=None, max_points=None, allow_late_start=False):
    """RunLog of the vehicle under `namespace` (default: the only one in the bag). `bag`: a
    path, a BagStream or a read Bag. Raises LateStart when a role's topic starts late (a
    recorder that joined after the run began) unless allow_late_start."""
    if not hasattr(bag, "messages") and not isinstance(bag, BagStream):
        bag = BagStream(bag)
    log = RunLog(max_points=max_points)
    log.actuators = ActuatorLog(max_points)
    topics, firsts, first_target, first_log, columns, from_topics = {}, {}, None, None, None, None
    msgs = bag.messages if hasattr(bag, "messages") else bag
    it = progress(msgs) if progress else msgs
    for m in it:
        role = topics.get(m.topic, 0)
        if role == 0:
            role = topics[m.topic] = _role_of(m.topic, namespace)
            if role is not None and list(topics.values()).count(role) > 1:
                others = [t for t, r in topics.items() if r == role]
                raise BagReadError(f"{bag.path}: several topics end in /{role} ({others}): give a namespace")
        if role is None:
            continue
        if columns is None:      # the stored parameters come before the first message (a stream reads them then)
            columns = _effort_columns(bag)
            log.set_effort_columns(columns)
            route = _route(bag)
            if route is not None:
                log.set_route(*route)
            else:
                from_topics = _RouteFromTopics(log)
        if role in ROUTE_TOPICS:
            if from_topics is not None:
                from_topics.add(role, m.data)
            continue
        if role in ACTUATOR_TOPICS:
            try:
                log.actuators.add(role, m.data)
            except (BadMessage, cdr.CdrError):
                pass                 # a rejected command is the run's, its figure does without it
            continue
        if first_log is None:
            first_log = m.log_time
        cls, method, decode = ROLES[role]
        try:
            k, value = decode(m.data)
        except BadMessage:
            try:       # rejected by the nodes as well, or not a message of this type at all?
                deserialize_message(m.data, cls)
            except Exception as exc:  # the rmw raises a generic error on bad CDR
                raise BagReadError(f"{bag.path}: a {m.topic} message does not decode as {cls.__name__} "
                                   f"({exc})") from None
            continue
        getattr(log, method)(k, value)
        if role not in firsts:
            firsts[role] = k
            if role == "guidance/status" and len(value):
                first_target = int(round(value[0]))
    missing = [r for r in ROLES if r not in firsts and r not in OPTIONAL]
    if missing:
        raise BagReadError(f"{bag.path}: no {missing[0]} messages: not a run of the three nodes")
    if not allow_late_start:
        lost = getattr(bag, "lost_from", None)
        if lost is not None and first_log is not None and lost < first_log:
            raise LateStart(f"{bag.path}: the start of the run is in a damaged chunk (its messages from "
                            f"{lost * 1e-9:.2f} s on are lost; the first readable step is at "
                            f"{first_log * 1e-9:.2f} s): --allow-late-start reports the rest anyway")
        check_start(bag.path, firsts, first_target)
    return log


def check_start(path, firsts, first_target):
    """Refuse a recording that lacks the start of the run."""
    answers = min(v for r, v in firsts.items() if r != "odom")
    late = {r: v for r, v in firsts.items() if v > answers + LATE_TOLERANCE_NS}
    if late:
        raise LateStart(f"{path}: the recording starts late on " + ", ".join(
            f"{r} (first message at {v * 1e-9:.2f} s)" for r, v in late.items())
            + f", the run at {answers * 1e-9:.2f} s: the recorder joined after the run began "
            "(metrics would miss its start; --allow-late-start reports it anyway)")
    if first_target is not None and first_target > FIRST_TARGET:
        raise LateStart(f"{path}: the first recorded guidance status already targets waypoint {first_target}: "
                        "the start of the mission is not in the recording (--allow-late-start reports it anyway)")
