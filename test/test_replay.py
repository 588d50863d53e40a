"""Replay (ours and another tool's bags), offline re-run, and broken files."""
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from nav_msgs.msg import Odometry  # noqa: E402
from std_msgs.msg import String  # noqa: E402

from auv_fsmc.nodes.runtime import make_executor  # noqa: E402
from auv_fsmc.recording.reader import BagReadError, read_bag  # noqa: E402
from auv_fsmc.recording.replay import Player  # noqa: E402
from auv_fsmc.recording.rerun import rerun  # noqa: E402
from helpers import chunk_data  # noqa: E402
from rosutil import fresh_domain_id  # noqa: E402

BIN = Path(sys.executable).parent
pytestmark = pytest.mark.ros


@pytest.fixture(scope="module")
def foreign_bag(tmp_path_factory):
    """A bag written by rosbags' writer (MCAP storage), which is not our code."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore
    ts = get_typestore(Stores.ROS2_JAZZY)
    path = tmp_path_factory.mktemp("foreign") / "bag"
    S = ts.types["std_msgs/msg/String"]
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        c = w.add_connection("/chatter", S.__msgtype__, typestore=ts)
        for k in range(20):
            w.write(c, 1_000_000_000 + k * 10_000_000, ts.serialize_cdr(S(data=f"hello {k}"), S.__msgtype__))
    return path


def _listen(ros, topic, cls):
    node = rclpy.create_node("listener", context=ros.context)
    got = []
    # deep enough for every message played: these tests check what is played, not flow control
    # (with 100, a loaded machine let keep-last drop 252 of 945)
    node.create_subscription(cls, topic, got.append, 10_000)
    return node, got


def _play(ros, bag, **kw):
    node = rclpy.create_node("player", context=ros.context)
    ex = make_executor("single", context=ros.context)
    player = Player(node, bag, **kw)
    return node, ex, player


def test_replays_a_bag_written_by_another_tool_with_remapping(ros, foreign_bag):
    bag = read_bag(foreign_bag)
    lnode, got = _listen(ros, "/talk", String)
    pnode, ex, player = _play(ros, bag, remap={"/chatter": "/talk"}, rate=4.0)
    ex.add_node(lnode)
    ex.add_node(pnode)
    end = time.monotonic() + 10
    while player.pubs["/chatter"].get_subscription_count() < 1 and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.05)
    assert player.play(ex) == 20
    end = time.monotonic() + 5
    while len(got) < 20 and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.05)
    assert [m.data for m in got] == [f"hello {k}" for k in range(20)]


def test_replays_our_run_filtered_from_an_offset(ros, recorded_run):
    bag = read_bag(recorded_run)
    lnode, got = _listen(ros, "/odom", Odometry)
    pnode, ex, player = _play(ros, bag, topics=["/odom"], rate=50.0, start_offset=100.0)
    ex.add_node(lnode)
    ex.add_node(pnode)
    end = time.monotonic() + 10
    while player.pubs["/odom"].get_subscription_count() < 1 and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.05)
    n = player.play(ex)
    end = time.monotonic() + 5
    while len(got) < n and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.05)
    assert n == len([m for m in bag.messages if m.topic == "/odom" and m.log_time >= bag.messages[0].log_time
                     + 100_000_000_000])
    assert len(got) == n and got[0].header.stamp.sec >= 100


@pytest.fixture(scope="module")
def recorded_run(tmp_path_factory):
    from rosutil import record_mission
    return record_mission(tmp_path_factory)[0]


def test_offline_rerun_reproduces_the_recorded_commands(recorded_run):
    bag = read_bag(recorded_run)
    same = rerun(bag)
    assert same["steps"] > 1500 and same["max"] < 1e-9
    changed = rerun(bag, overrides={"heave.k": 10.0})
    assert changed["heave"] > 1.0 and changed["yaw"] < 1e-9


def test_broken_files_give_clear_errors(tmp_path, recorded_run):
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all")
    with pytest.raises(BagReadError, match="not an MCAP file"):
        read_bag(junk)
    with pytest.raises(BagReadError, match="no such file"):
        read_bag(tmp_path / "none.mcap")
    data = recorded_run.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 6 // 10])
    bag = read_bag(cut)
    assert bag.truncated and 0 < len(bag.messages) < len(read_bag(recorded_run).messages)
    flipped = bytearray(data)
    chunks = chunk_data(recorded_run)
    start, end = chunks[len(chunks) // 2]                        # corrupt a chunk in the middle
    mid = (start + end) // 2
    flipped[mid:mid + min(64, (end - start) // 4)] = bytes(min(64, (end - start) // 4))
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(flipped))
    assert read_bag(bad).truncated
    env = dict(os.environ, ROS_DOMAIN_ID=str(fresh_domain_id()))
    for exe, f in (("mission_report", junk), ("mcap_replay", junk), ("mcap_rerun", junk)):
        p = subprocess.run([str(BIN / exe), str(f)], capture_output=True, text=True, timeout=60, env=env,
                           cwd=tmp_path)
        assert p.returncode == 2 and "not an MCAP file" in p.stderr and "Traceback" not in p.stderr, exe
    p = subprocess.run([str(BIN / "mission_report"), str(cut), "--out", str(tmp_path / "r")], capture_output=True,
                       text=True, timeout=120, env=env)
    assert p.returncode == 0 and "truncated" in p.stderr and "Traceback" not in p.stderr
    assert np.isfinite(float(p.stdout.split("| heave [m] | ")[1].split(" |")[0]))


def test_the_cli_waits_for_a_late_subscriber_and_says_what_it_published(tmp_path, foreign_bag):
    """A subscriber that starts 3 s after mcap_replay (a slow machine) still gets every message:
    the player waits (bounded) until the subscribers it is told to expect are matched."""
    domain = fresh_domain_id()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    p = subprocess.Popen([str(BIN / "mcap_replay"), str(foreign_bag), "--rate", "20", "--expect-subscribers", "1",
                          "--wait-for-subscribers", "120", "--quiet"], env=env, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(3.0)
        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=domain)
        node = rclpy.create_node("late_listener", context=ctx)
        got = []
        node.create_subscription(String, "/chatter", got.append, 100)
        ex = make_executor("single", context=ctx)
        ex.add_node(node)
        end = time.monotonic() + 120
        while len(got) < 20 and time.monotonic() < end and p.poll() is None:
            ex.spin_once(timeout_sec=0.05)
        for _ in range(20):
            ex.spin_once(timeout_sec=0.05)
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        _, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 0, err
    assert [m.data for m in got] == [f"hello {k}" for k in range(20)]
    assert "20 messages published: /chatter 20" in err and "warning" not in err


def test_the_cli_refuses_hostile_wait_options(foreign_bag):
    for opt in (["--wait-for-subscribers", "nan"], ["--wait-for-subscribers", "-1"], ["--expect-subscribers", "-2"]):
        p = subprocess.run([str(BIN / "mcap_replay"), str(foreign_bag), *opt], capture_output=True, text=True,
                           timeout=60)
        assert p.returncode == 2 and opt[0] in p.stderr and "Traceback" not in p.stderr, opt


def test_rerun_checks_every_wrench_component_the_pitch_moment_too(tmp_path_factory):
    """The REMUS flies depth through pitch: a pitch-gain change moves M, which a check of X, Z and N
    alone reported as unchanged. Re-run from the path, streamed."""
    from rosutil import record_mission
    bag = record_mission(tmp_path_factory, "remus_survey.yaml", {"plant_sim": {"t_max": 40.0}})[0]
    same = rerun(bag)
    assert same["steps"] > 350 and same["max"] < 1e-9
    changed = rerun(bag, overrides={"pitch.k": 30.0})
    assert changed["pitch"] > 0.05 and changed["max"] == max(changed[d] for d in
                                                             ("surge", "sway", "heave", "roll", "pitch", "yaw"))
