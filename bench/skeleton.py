"""The lock-step's floor: the three nodes' topic graph with no computation (`make bench`'s skeleton row).

Three rclpy nodes with the nodes' names, topics, message types and QoS (wire/topics.py) and use_sim_time (so each
subscribes to /clock, as the real ones do), and the package's MCAP recorder on the same topics, in one
EventsExecutor, passing fixed serialized messages in lock-step: the plant publishes /clock and odometry, the
guidance answers the odometry with its reference, acceleration and status, the controller answers the
reference with a wrench and its state, and the wrench releases the plant's next step. What it measures is what
rclpy, DDS and the recorder take for the graph; the three nodes' row against it is what their adapters and the
core add.
"""
import time

from geometry_msgs.msg import AccelStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from auv_fsmc.apps.mission_runner import RECORDED
from auv_fsmc.nodes.runtime import make_executor
from auv_fsmc.recording.recorder_node import McapRecorder
from auv_fsmc.wire import cdr
from auv_fsmc.wire.topics import TOPICS

DT_NS = 100_000_000      # the paper's dt, 0.1 s


def _payloads():
    """Serialized messages of about the real nodes' sizes (frames and names set)."""
    odom = Odometry()
    odom.header.frame_id, odom.child_frame_id = "odom", "base_link"
    status = JointState(name=["waypoint", "cross_track", "along_track", "complete", "circling"],
                        position=[0.0] * 5)
    state = JointState(name=[f"x{i}" for i in range(30)], position=[0.0] * 30)
    wrench = WrenchStamped()
    wrench.header.frame_id = "base_link"
    accel = AccelStamped()
    accel.header.frame_id = "odom"
    return {k: serialize_message(m) for k, m in
            {"odom": odom, "status": status, "state": state, "wrench": wrench, "accel": accel}.items()}


def _pub(node, cls, name):
    return node.create_publisher(cls, name, TOPICS[name][1])


def _sub(node, cls, name, callback):
    """A raw subscription with the QoS the topic's publishers offer."""
    node.create_subscription(cls, name, callback, TOPICS[name][1], raw=True)


class _Skeleton:
    """The three raw-byte nodes (and the recorder) of one run of `steps` lock-steps."""

    def __init__(self, context, steps, record):
        sim = [Parameter("use_sim_time", value=True)]
        self.nodes, self.steps, self.k, self.raw = [], steps, 0, _payloads()
        self.recorder = None
        if record is not None:
            self.recorder = McapRecorder(output=record, topic_types=RECORDED, time_source="clock", message_info=False,
                                         exclude=(), context=context,
                                         parameter_overrides=[Parameter("discovery_period", value=1.0)])
            self.nodes.append(self.recorder)
        plant, guidance, controller = (Node(n, context=context, parameter_overrides=sim)
                                       for n in ("plant_sim", "los_guidance", "fsmc_controller"))
        self.nodes += [plant, guidance, controller]
        self.odom = _pub(plant, Odometry, "odom")
        self.clock = _pub(plant, Clock, "/clock")
        _sub(plant, WrenchStamped, "cmd_wrench", self._on_cmd)
        self.ref = _pub(guidance, Odometry, "guidance/reference")
        self.accel = _pub(guidance, AccelStamped, "guidance/accel")
        self.status = _pub(guidance, JointState, "guidance/status")
        _sub(guidance, Odometry, "odom", self._on_odom)
        self.cmd = _pub(controller, WrenchStamped, "cmd_wrench")
        self.state = _pub(controller, JointState, "controller/state")
        _sub(controller, Odometry, "odom", lambda m: None)
        _sub(controller, AccelStamped, "guidance/accel", lambda m: None)
        _sub(controller, Odometry, "guidance/reference", self._on_ref)
        self.executor = make_executor("events", context=context)
        for n in self.nodes:
            self.executor.add_node(n)

    def _matched(self):
        need = {self.odom: 2 + (self.recorder is not None), self.ref: 1, self.accel: 1, self.cmd: 1}
        return all(p.get_subscription_count() >= n for p, n in need.items())

    def _publish_step(self):
        self.clock.publish(cdr.pack_clock(self.k * DT_NS))     # as plant_sim packs it
        self.odom.publish(self.raw["odom"])

    def _on_odom(self, _):
        self.ref.publish(self.raw["odom"])
        self.accel.publish(self.raw["accel"])
        self.status.publish(self.raw["status"])

    def _on_ref(self, _):
        self.cmd.publish(self.raw["wrench"])
        self.state.publish(self.raw["state"])

    def _on_cmd(self, _):
        self.k += 1
        if self.k < self.steps:
            self._publish_step()

    def run(self, wall_limit=120.0):
        """x real time of the lock-step (steps dt over the wall time from the first step to the last wrench)."""
        t0 = time.monotonic()
        while not self._matched() and time.monotonic() - t0 < 10.0:
            self.executor.spin_once(timeout_sec=0.01)
        start = time.monotonic()
        self._publish_step()
        while self.k < self.steps and time.monotonic() - start < wall_limit:
            self.executor.spin_once(timeout_sec=0.05)
        wall = time.monotonic() - start
        if self.k < self.steps:
            raise RuntimeError(f"the skeleton stalled at step {self.k} of {self.steps}")
        return self.steps * DT_NS * 1e-9 / wall

    def destroy(self):
        if self.recorder is not None:
            self.recorder.close()
        self.executor.shutdown()
        for n in self.nodes:
            n.destroy_node()


def skeleton_lockstep(context, steps, record=None):
    """x real time of `steps` lock-steps of the skeleton on an initialised rclpy context (record: the MCAP
    file's path, or None for no recorder)."""
    sk = _Skeleton(context, steps, record)
    try:
        return sk.run()
    finally:
        sk.destroy()
