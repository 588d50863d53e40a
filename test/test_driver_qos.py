"""A vehicle driver nobody here wrote: best-effort odometry (the sensor-data QoS of mavros and most
drivers) in REP-105 frames (odom -> base_link), in real time, answered by the project's
guidance and controller run as separate processes; a fixed QoS that cannot match is an ERROR."""
import sys
import time
from pathlib import Path

import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data  # noqa: E402

from auv_fsmc.nodes.fsmc_controller import FsmcControllerNode  # noqa: E402
from auv_fsmc.nodes.health import ERROR  # noqa: E402
from auv_fsmc.nodes.inputs import unmatched, wanted_qos  # noqa: E402
from auv_fsmc.nodes.runtime import make_executor  # noqa: E402
from auv_fsmc.wire.messages import fill_odometry  # noqa: E402
from helpers import nav  # noqa: E402
from rosutil import fresh_domain_id, start_nodes, stop_nodes  # noqa: E402

BIN = Path(sys.executable).parent
pytestmark = pytest.mark.ros
R, BE = ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT
V, TL = DurabilityPolicy.VOLATILE, DurabilityPolicy.TRANSIENT_LOCAL


class _Pub:
    def __init__(self, rel, dur=V, name="drv", ns="/"):
        self.qos_profile = QoSProfile(depth=5, reliability=rel, durability=dur)
        self.node_name, self.node_namespace = name, ns


def test_the_choice_follows_rosbag2s_rule():
    assert wanted_qos("auto", []) == (R, V)                     # nobody yet: reliable
    assert wanted_qos("auto", [_Pub(R).qos_profile]) == (R, V)
    assert wanted_qos("auto", [_Pub(R).qos_profile, _Pub(BE).qos_profile]) == (BE, V)   # one best effort: all
    assert wanted_qos("reliable", [_Pub(BE).qos_profile]) == (R, V)                     # fixed stays fixed
    assert wanted_qos("best_effort", [_Pub(R).qos_profile]) == (BE, V)
    assert wanted_qos("auto", [_Pub(R, TL).qos_profile], follow_durability=True) == (R, TL)
    assert wanted_qos("auto", [_Pub(R, TL).qos_profile, _Pub(R, V).qos_profile], follow_durability=True) == (R, V)
    assert wanted_qos("auto", [_Pub(R, TL).qos_profile]) == (R, V)    # the nodes never ask for history


def test_what_cannot_be_matched():
    pubs = [_Pub(R, name="a"), _Pub(BE, name="b"), _Pub(R, V, name="c")]
    assert [p.node_name for p in unmatched(R, V, pubs)] == ["b"]
    assert unmatched(BE, V, pubs) == []
    assert [p.node_name for p in unmatched(BE, TL, pubs)] == ["a", "b", "c"]


def _spin_until(ex, cond, deadline=30.0):
    end = time.monotonic() + deadline
    while time.monotonic() < end and not cond():
        ex.spin_once(timeout_sec=0.05)
    return cond()


@pytest.mark.parametrize("policy", ["auto", "reliable"])
def test_a_best_effort_driver_is_heard_or_reported(ros, policy):
    """auto: the controller's odometry input turns best effort and answers; reliable (fixed): no
    command, and diagnostics says ERROR naming the topic and both QoS (never level 0 'ok')."""
    c = FsmcControllerNode(context=ros.context, parameter_overrides=[
        Parameter("input_qos", value=policy), Parameter("input_timeout", value=0.3)])
    drv = rclpy.create_node("driver", context=ros.context)
    pub = drv.create_publisher(Odometry, "odom", qos_profile_sensor_data)
    diags, cmds = [], []
    drv.create_subscription(DiagnosticArray, "diagnostics", lambda m: diags.append(m.status[0]), 10)
    drv.create_subscription(WrenchStamped, "cmd_wrench", cmds.append, qos_profile_sensor_data)
    ex = make_executor(context=ros.context)
    ex.add_node(c)
    ex.add_node(drv)
    sent = [0]

    def send():
        sent[0] += 1
        pub.publish(fill_odometry(Odometry(), nav(), sent[0] * 100_000_000, "world", "base_link"))
    drv.create_timer(0.1, send)
    try:
        if policy == "auto":
            # no reference comes (no guidance runs): the controller answers with its safe action
            assert _spin_until(ex, lambda: c.stats["safe_commands"] > 0 or c.stats["commands"] > 0), c.stats
            assert _spin_until(ex, lambda: any(d.message.startswith("no reference") for d in diags)), diags[-3:]
            assert all("QoS mismatch" not in d.message for d in diags)
            assert c.inputs[0].qos_text == "best_effort/volatile"
        else:
            assert _spin_until(ex, lambda: any(d.level == ERROR for d in diags)), [d.message for d in diags[-3:]]
            bad = next(d for d in diags if "QoS mismatch" in d.message)
            assert "/odom" in bad.message and "/driver offers best_effort" in bad.message
            assert "requests reliable" in bad.message
            assert c.stats["commands"] == 0 and c._odom is None and sent[0] > 5
    finally:
        ex.shutdown()
        c.destroy_node()
        drv.destroy_node()


def test_a_best_effort_rep105_driver_in_real_time_is_answered_by_separate_processes(tmp_path):
    """The done-when of the seams issue: guidance and controller as their own processes, the
    driver best effort, frames odom -> base_link, wall time; once the chain has answered once (its
    discovery done), at least 80 % of its odometry over 8 s gets a command stamped with it."""
    domain = fresh_domain_id()
    params = tmp_path / "driver.yaml"
    params.write_text("".join(f"{n}:\n  ros__parameters:\n    use_sim_time: false\n    world_frame: odom\n"
                              "    body_frame: base_link\n" for n in ("los_guidance", "fsmc_controller")))
    procs = start_nodes(("los_guidance", "fsmc_controller"), domain, "--params-file", params)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    drv = rclpy.create_node("driver", context=ctx)
    pub = drv.create_publisher(Odometry, "odom", qos_profile_sensor_data)
    answered = set()
    drv.create_subscription(WrenchStamped, "cmd_wrench",
                            lambda m: answered.add(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec),
                            qos_profile_sensor_data)
    ex = make_executor("single", context=ctx)
    ex.add_node(drv)
    stamps = []
    try:
        # both nodes up and subscribed (a slow start on a busy machine is allowed for)
        assert _spin_until(ex, lambda: drv.count_subscribers("/odom") >= 2, 120.0), \
            {n: p.poll() for n, p in procs.items()}
        # the chain closed: guidance -> controller is discovered too (its own pair of processes, on a busy
        # machine seconds after /odom's subscriptions); until then odometry has no reference to be answered with
        t_up = time.monotonic() + 120.0
        while not answered and time.monotonic() < t_up:
            pub.publish(fill_odometry(Odometry(), nav(u=0.5), time.time_ns(), "odom", "base_link"))
            _spin_until(ex, lambda: bool(answered), 0.1)
        assert answered, "no command for any odometry within 120 s of the nodes' subscriptions"
        t_end = time.monotonic() + 8.0
        next_t = time.monotonic()
        while time.monotonic() < t_end:
            ex.spin_once(timeout_sec=max(0.0, next_t - time.monotonic()))
            if time.monotonic() >= next_t:
                ns = time.time_ns()
                pub.publish(fill_odometry(Odometry(), nav(u=0.5), ns, "odom", "base_link"))
                stamps.append(ns)
                next_t += 0.1
        _spin_until(ex, lambda: stamps[-1] in answered, 5.0)
        share = len(answered & set(stamps)) / len(stamps)
        assert share >= 0.8, f"{len(answered & set(stamps))} of {len(stamps)} odometry messages answered"
    finally:
        ex.shutdown()
        drv.destroy_node()
        rclpy.try_shutdown(context=ctx)
        stop_nodes(procs)


def test_the_recorder_records_a_best_effort_driver(ros, tmp_path):
    """Told to record odom before anyone publishes it (reliable, as the package's plant offers),
    the recorder meets a best-effort driver once it appears and records its messages."""
    from auv_fsmc.recording.reader import read_bag
    from auv_fsmc.recording.recorder_node import McapRecorder
    rec = McapRecorder(output=tmp_path / "bag" / "bag_0.mcap", topic_types={"/odom": "nav_msgs/msg/Odometry"},
                       message_info=False, context=ros.context)
    drv = rclpy.create_node("driver", context=ros.context)
    pub = drv.create_publisher(Odometry, "odom", qos_profile_sensor_data)
    ex = make_executor(context=ros.context)
    ex.add_node(rec)
    ex.add_node(drv)
    n = [0]

    def send():
        n[0] += 1
        pub.publish(fill_odometry(Odometry(), nav(), n[0] * 100_000_000, "odom", "base_link"))
    drv.create_timer(0.05, send)
    try:
        assert _spin_until(ex, lambda: rec.writer.counts["/odom"] >= 10), dict(rec.writer.counts)
    finally:
        ex.shutdown()
        rec.close()
        drv.destroy_node()
        rec.destroy_node()
    bag = read_bag(tmp_path / "bag")
    assert bag.counts()["/odom"] >= 10
