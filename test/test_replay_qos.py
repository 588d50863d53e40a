"""mcap_replay offers what rosbag2's player offers, for bags whose recorded QoS came from
discovery (history `unknown`, depth 0) or names policies a publisher cannot take."""
import time

import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from std_msgs.msg import String  # noqa: E402

from auv_fsmc.nodes.runtime import make_executor  # noqa: E402
from auv_fsmc.recording.qos_yaml import adapt_offer, load_profiles  # noqa: E402
from auv_fsmc.recording.reader import read_bag  # noqa: E402
from auv_fsmc.recording.replay import Player  # noqa: E402

pytestmark = pytest.mark.ros
N = 30


def rosbags_bag(path, qos_kw):
    """A bag written by rosbags (not our code) with the given recorded offer."""
    from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness, QosReliability,
                                    QosTime)
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore
    ts = get_typestore(Stores.ROS2_JAZZY)
    S = ts.types["std_msgs/msg/String"]
    inf = QosTime(sec=9223372036, nsec=854775807)
    kw = dict(history=QosHistory.UNKNOWN, depth=0, reliability=QosReliability.RELIABLE,
              durability=QosDurability.VOLATILE, deadline=inf, lifespan=inf,
              liveliness=QosLiveliness.AUTOMATIC, liveliness_lease_duration=inf,
              avoid_ros_namespace_conventions=False)
    names = {"history": QosHistory, "reliability": QosReliability, "durability": QosDurability,
             "liveliness": QosLiveliness}
    kw.update({k: names[k][v] if k in names else v for k, v in qos_kw.items()})
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        c = w.add_connection("/chatter", S.__msgtype__, typestore=ts, offered_qos_profiles=[Qos(**kw)])
        for k in range(N):
            w.write(c, 1_000_000_000 + k * 5_000_000, ts.serialize_cdr(S(data=f"m{k}"), S.__msgtype__))
    return path


def play_and_count(ros, bag, sub_qos):
    node = rclpy.create_node("listener", context=ros.context)
    got = []
    node.create_subscription(String, "/chatter", lambda m: got.append(m.data), sub_qos)
    pnode = rclpy.create_node("player", context=ros.context)
    ex = make_executor("single", context=ros.context)
    ex.add_node(node)
    ex.add_node(pnode)
    player = Player(pnode, bag, rate=2.0)
    end = time.monotonic() + 10
    while player.pubs["/chatter"].get_subscription_count() < 1 and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.02)
    player.play(ex)
    end = time.monotonic() + 5
    while len(got) < N and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.02)
    return got, player.pubs["/chatter"]


RELIABLE_SUB = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


@pytest.mark.parametrize("qos_kw, sub_qos", [
    ({}, RELIABLE_SUB),                                                      # rosbag2 Jazzy from Fast DDS
    ({"reliability": "UNKNOWN", "durability": "UNKNOWN", "liveliness": "UNKNOWN"}, RELIABLE_SUB),
    ({"history": "SYSTEM_DEFAULT", "reliability": "SYSTEM_DEFAULT"}, RELIABLE_SUB),
    ({"durability": "TRANSIENT_LOCAL"},
     QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)),
])
def test_a_bag_with_discovery_qos_replays_every_message(ros, tmp_path, qos_kw, sub_qos):
    bag = read_bag(rosbags_bag(tmp_path / "bag", qos_kw))
    got, pub = play_and_count(ros, bag, sub_qos)
    assert got == [f"m{k}" for k in range(N)]
    q = pub.qos_profile
    assert q.history == HistoryPolicy.KEEP_LAST and q.depth == 10           # rosbag2's default_history()
    assert q.reliability == ReliabilityPolicy.RELIABLE


def test_offers_follow_rosbag2s_rule():
    base = dict(history=HistoryPolicy.UNKNOWN, depth=0)
    be = QoSProfile(reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.TRANSIENT_LOCAL, **base)
    rel = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE, **base)
    q = adapt_offer([be, be])                       # effectively the same: the recorded offer, default history
    assert (q.reliability, q.durability, q.history, q.depth) == (
        ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.TRANSIENT_LOCAL, HistoryPolicy.KEEP_LAST, 10)
    for mixed in ([be, rel], []):                    # mixed offers, or none: rosbag2's default offer
        q = adapt_offer(mixed)
        assert (q.reliability, q.durability, q.depth) == (ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE, 10)
    # the YAML a Humble-era bag writes (integers) reads as the same policies
    text = "- history: 3\n  depth: 0\n  reliability: 2\n  durability: 1\n"
    q = adapt_offer(load_profiles(text))
    assert (q.reliability, q.durability) == (ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.TRANSIENT_LOCAL)


@pytest.mark.slow
def test_a_bag_of_the_standalone_recorder_replays_every_message(ros, tmp_path):
    """The standalone recorder takes its offers from discovery, as rosbag2 does: history unknown."""
    import signal

    import yaml
    from nav_msgs.msg import Odometry

    from test_recorder_process import record_talker
    out = tmp_path / "s" / "s_0.mcap"
    record_talker(out, 200, signal.SIGINT)
    bag = read_bag(out)
    offered = yaml.safe_load(bag.channels["/odom"][1]["offered_qos_profiles"])
    assert offered and offered[0]["history"] == "unknown"       # the case that used to crash the player
    node = rclpy.create_node("listener", context=ros.context)
    got = []
    node.create_subscription(Odometry, "/odom", lambda m: got.append(m.pose.pose.position.x), RELIABLE_SUB)
    pnode = rclpy.create_node("player", context=ros.context)
    ex = make_executor("single", context=ros.context)
    ex.add_node(node)
    ex.add_node(pnode)
    player = Player(pnode, bag, rate=4.0, topics=["/odom"])
    end = time.monotonic() + 10
    while player.pubs["/odom"].get_subscription_count() < 1 and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.02)
    player.play(ex)
    end = time.monotonic() + 5
    while len(got) < 200 and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.02)
    assert got == [float(k) for k in range(200)]


def test_a_streamed_bag_plays_what_the_read_bag_plays(ros, tmp_path):
    """mcap_replay streams the file (memory does not grow with the bag): the same messages, at the
    same times, as from the bag read whole, with a topic filter and a start offset."""
    path = rosbags_bag(tmp_path / "bag", {})
    node = rclpy.create_node("player", context=ros.context)
    for kw in ({}, {"topics": ["/chatter"], "start_offset": 0.05}):
        whole = Player(node, read_bag(path), **kw)
        streamed = Player(node, path, **kw)
        a = [(m.topic, m.log_time, m.data) for m in whole.messages]
        b = [(m.topic, m.log_time, m.data) for m in streamed.messages]
        assert a == b and whole.t0 == streamed.t0 and len(a) == (N if not kw else N - 10)


@pytest.mark.parametrize("policy", ["reliability", "durability", "deadline", "liveliness"])
def test_offers_that_differ_in_one_policy_alone_give_the_default(policy):
    """rosbag2's own test cases, one policy at a time: two offers that agree in all but `policy`
    are mixed, so the player offers the default (reliable, volatile, keep-last 10)."""
    from rclpy.duration import Duration
    from rclpy.qos import LivelinessPolicy
    base = dict(history=HistoryPolicy.UNKNOWN, depth=0, reliability=ReliabilityPolicy.BEST_EFFORT,
                durability=DurabilityPolicy.TRANSIENT_LOCAL)
    other = dict(base)
    other.update({"reliability": {"reliability": ReliabilityPolicy.RELIABLE},
                  "durability": {"durability": DurabilityPolicy.VOLATILE},
                  "deadline": {"deadline": Duration(seconds=1)},
                  "liveliness": {"liveliness": LivelinessPolicy.MANUAL_BY_TOPIC}}[policy])
    a, b = QoSProfile(**base), QoSProfile(**other)
    q = adapt_offer([a, b])
    assert (q.reliability, q.durability, q.depth) == (ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE, 10)
    same = adapt_offer([a, QoSProfile(**base)])            # identical offers: the recorded one
    assert (same.reliability, same.durability) == (ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.TRANSIENT_LOCAL)
