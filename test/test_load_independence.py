"""A lock-step run is defined by sim time: the same run on an idle machine and beside two CPU hogs
writes the same messages (topics, counts, payloads) and the same metrics; the controller's
watchdogs run on sim time, so wall time spent waiting changes nothing."""
import json
import subprocess
import sys
import time

import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402

from auv_fsmc.apps.mission_runner import Mission  # noqa: E402
from auv_fsmc.core.paths import config_dir  # noqa: E402
from auv_fsmc.nodes.fsmc_controller import FsmcControllerNode  # noqa: E402
from auv_fsmc.nodes.runtime import make_executor  # noqa: E402
from auv_fsmc.recording.reader import read_bag  # noqa: E402
from auv_fsmc.wire import qos  # noqa: E402
from auv_fsmc.wire.messages import fill_odometry  # noqa: E402
from helpers import nav  # noqa: E402
from rosutil import RosContext  # noqa: E402

pytestmark = [pytest.mark.ros, pytest.mark.slow]
WALL_STAMPED = ("/rosout", "/parameter_events")     # rcl stamps these with the wall clock by design


def _record(out, hogs):
    procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(hogs)]
    ctx = RosContext()
    try:
        m = Mission(config_dir() / "remus_survey.yaml", {"plant_sim": {"t_max": 60.0}}, context=ctx.context,
                    record=out)
        try:
            m.run(wall_limit=600.0)
            return m.log.metrics(), dict(m.plant.stats), dict(m.controller.stats)
        finally:
            m.destroy()
    finally:
        for p in procs:
            p.kill()
            p.wait()
        ctx.shutdown()


def _diagnostics(data):
    """A DiagnosticArray's content: rclpy's serializer leaves the CDR padding after strings
    uninitialised, so two equal messages may differ in their bytes."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.serialization import deserialize_message
    m = deserialize_message(data, DiagnosticArray)
    return (m.header.stamp.sec, m.header.stamp.nanosec, tuple(
        (s.level, s.name, s.message, s.hardware_id, tuple((kv.key, kv.value) for kv in s.values)) for s in m.status))


def _content(bag_dir):
    """Per topic, the messages in order: the bytes (the package packs its per-step messages itself,
    padding zeroed), the content for diagnostics."""
    out = {}
    for msg in read_bag(bag_dir).messages:
        if msg.topic not in WALL_STAMPED:
            out.setdefault(msg.topic, []).append(_diagnostics(msg.data) if msg.topic == "/diagnostics" else msg.data)
    return out


def test_a_lockstep_run_writes_the_same_bag_beside_two_cpu_hogs(tmp_path):
    quiet = _record(tmp_path / "quiet" / "bag" / "bag_0.mcap", 0)
    loaded = _record(tmp_path / "loaded" / "bag" / "bag_0.mcap", 2)
    a, b = _content(tmp_path / "quiet" / "bag"), _content(tmp_path / "loaded" / "bag")
    assert sorted(a) == sorted(b)
    for topic in a:
        assert len(a[topic]) == len(b[topic]) and a[topic] == b[topic], topic
    # one command per odometry: the 600 steps to t_max and the answer to the last odometry
    assert len(a["/cmd_wrench"]) == len(a["/odom"]) == quiet[1]["steps"] + 1 == 601
    assert len(a["/diagnostics"]) > 100                      # diagnostics too: once per sim second, per node
    assert json.dumps(quiet[0], sort_keys=True) == json.dumps(loaded[0], sort_keys=True)
    for stats in (quiet, loaded):
        assert stats[1]["timeouts"] == stats[1]["resends"] == 0 and stats[2]["zero_commands_no_odom"] == 0


def test_the_controllers_watchdog_runs_on_sim_time(ros):
    """With use_sim_time, odometry and no reference: while sim time stands still, wall seconds pass
    and nothing happens; once /clock moves past input_timeout, the safe action comes."""
    c = FsmcControllerNode(context=ros.context, parameter_overrides=[
        Parameter("use_sim_time", value=True), Parameter("input_timeout", value=0.5)])
    drv = rclpy.create_node("sim", context=ros.context)
    clock = drv.create_publisher(Clock, "/clock", qos.CLOCK)
    odom = drv.create_publisher(Odometry, "odom", qos.DATA)
    cmds = []
    drv.create_subscription(WrenchStamped, "cmd_wrench", cmds.append, qos.DATA)
    ex = make_executor(context=ros.context)
    ex.add_node(c)
    ex.add_node(drv)

    def spin(seconds, until=lambda: False):
        end = time.monotonic() + seconds
        while time.monotonic() < end and not until():
            ex.spin_once(timeout_sec=0.02)

    def tick(sec):
        m = Clock()
        m.clock.sec = sec
        clock.publish(m)
    try:
        end = time.monotonic() + 30.0
        while time.monotonic() < end and c.get_clock().now().nanoseconds < 10**9:
            tick(1)
            spin(0.05)
        odom.publish(fill_odometry(Odometry(), nav(t=1.0), 10**9, "world", "base_link"))
        spin(30.0, lambda: c._odom is not None)
        assert c._odom is not None
        spin(1.5)                                # 3 input_timeouts of wall time, sim time still at 1 s
        assert c.stats["safe_commands"] == 0 and c.stats["zero_commands_no_odom"] == 0 and not cmds
        assert c.mode_state == "waiting"
        tick(2)                                  # 1 s of sim time later
        spin(30.0, lambda: bool(cmds))
        assert c.stats["safe_commands"] == 1 and c.mode_state == "safe", c.stats
    finally:
        ex.shutdown()
        c.destroy_node()
        drv.destroy_node()
