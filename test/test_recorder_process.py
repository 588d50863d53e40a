"""The standalone mcap_recorder: clean finish on SIGINT/SIGTERM, readable after SIGKILL, bad paths."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402

from auv_fsmc.wire import qos  # noqa: E402
from auv_fsmc.recording.reader import read_bag  # noqa: E402
from rosutil import fresh_domain_id  # noqa: E402

BIN = Path(sys.executable).parent
pytestmark = [pytest.mark.ros, pytest.mark.slow]


def start_recorder(domain, out, *extra):
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    return subprocess.Popen([str(BIN / "mcap_recorder"), "--ros-args", "-p", f"output:={out}",
                             "-p", "discovery_period:=0.1", "-p", "max_chunk_interval:=0.2", *extra],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def recorded(out, n, deadline=120.0):
    """Wait (on the file itself, not a fixed sleep) until n odometry messages are in the recorder's
    written chunks; a loaded machine may take far longer than the chunk interval."""
    from auv_fsmc.recording.reader import BagReadError
    end = time.monotonic() + deadline
    while time.monotonic() < end:
        try:
            if read_bag(out).counts().get("/odom", 0) >= n:
                return True
        except BagReadError:       # nothing written yet
            pass
        time.sleep(0.1)
    return False


def publish(domain, n, wait_for_recorder=True, out=None):
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node("talker", context=ctx)
    pub = node.create_publisher(Odometry, "odom", qos.DATA)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    end = time.monotonic() + 20
    while wait_for_recorder and pub.get_subscription_count() < 1 and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.05)
    assert pub.get_subscription_count() >= 1, "the recorder never subscribed"
    time.sleep(0.3)
    for k in range(n):
        m = Odometry()
        m.header.stamp.sec, m.pose.pose.position.x = k, float(k)
        pub.publish(m)
        if k % 50 == 0:
            ex.spin_once(timeout_sec=0.0)
            time.sleep(0.005)
    if out is not None:
        assert recorded(out, n), "the recorder did not write every message"
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)


def record_talker(out, n, sig):
    """The standalone recorder, on a domain of its own, records n odometry messages of a talker
    (x = 0, 1, ...) and is stopped by `sig`: (its exit code, its output)."""
    domain = fresh_domain_id()
    rec = start_recorder(domain, out)
    try:
        publish(domain, n, out=out)
    finally:
        rec.send_signal(sig)
        log = rec.communicate(timeout=30)[0]
    return rec.returncode, log


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_finishes_the_file(tmp_path, sig):
    out = tmp_path / "b" / "b_0.mcap"
    rc, log = record_talker(out, 500, sig)
    assert rc == 0, log
    bag = read_bag(out)
    assert not bag.truncated, bag.problem
    assert bag.counts()["/odom"] == 500
    from rclpy.serialization import deserialize_message
    xs = [deserialize_message(m.data, Odometry).pose.pose.position.x for m in bag.messages]
    assert xs == [float(k) for k in range(500)]     # every message, in order, values intact
    assert (out.parent / "metadata.yaml").is_file()


def test_sigkill_loses_nothing_older_than_the_chunk_interval(tmp_path):
    out = tmp_path / "k" / "k_0.mcap"
    record_talker(out, 800, signal.SIGKILL)
    bag = read_bag(out)
    assert bag.truncated              # no summary: the writer never finished
    assert bag.counts()["/odom"] == 800


@pytest.mark.parametrize("bad", ["/proc/no/such/dir/x.mcap", "/dev/null/x.mcap"])
def test_unwritable_output_is_a_clear_error(tmp_path, bad):
    env = dict(os.environ, ROS_DOMAIN_ID=str(fresh_domain_id()))
    p = subprocess.run([str(BIN / "mcap_recorder"), "--ros-args", "-p", f"output:={bad}"], env=env,
                       capture_output=True, text=True, timeout=30)
    assert p.returncode == 2 and "parameter output" in p.stderr and "cannot write" in p.stderr
    assert "Traceback" not in p.stderr
