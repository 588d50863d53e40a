"""A node that follows a run's topics and feeds them, translated, into a core RunLog (the
topics and their translation from the serialized bytes: wire/topics.py RUNLOG; raw
subscriptions, so no message objects are built)."""
from rclpy.node import Node

from ..core.control import EFFORT_COLUMNS
from ..core.runlog import RunLog
from ..wire import qos
from ..wire.messages import BadMessage
from ..wire.topics import RUNLOG
from ..nodes.clock_guard import guard_clock

DEPTH = 1000


def _keep(enter, decode):
    def cb(data):
        try:
            enter(*decode(data))
        except BadMessage:
            pass
    return cb


class RunRecorder(Node):
    def __init__(self, max_points=None, effort_columns=EFFORT_COLUMNS["heave"], route=None, **kwargs):
        """route: (waypoints (n, 3) NED, acceptance radius) the guidance flies, for the track's judgement."""
        super().__init__("run_recorder", **kwargs)
        guard_clock(self)
        self.log = RunLog(max_points=max_points, accelerations=True,   # the package's guidance hands them
                          effort_columns=effort_columns)
        if route is not None:
            self.log.set_route(*route)
        q = qos.DATA
        q = type(q)(history=q.history, depth=DEPTH, reliability=q.reliability, durability=q.durability)
        for topic, (cls, method, decode) in RUNLOG.items():
            self.create_subscription(cls, topic, _keep(getattr(self.log, method), decode), q, raw=True)

