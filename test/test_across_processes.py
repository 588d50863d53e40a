"""The three console scripts as separate processes on their own domain: a short mission over real DDS."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from sensor_msgs.msg import JointState  # noqa: E402

from auv_fsmc.core.paths import config_dir  # noqa: E402
from auv_fsmc.wire import qos  # noqa: E402
from rosutil import fresh_domain_id  # noqa: E402

BIN = Path(sys.executable).parent
pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_three_processes_complete_a_short_mission(tmp_path):
    domain = fresh_domain_id()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    params = str(config_dir() / "paper.yaml")
    # node-specific params-file entries win over `-p`, so the short route comes as a second file
    short = tmp_path / "short.yaml"
    short.write_text("los_guidance:\n  ros__parameters:\n"
                     "    waypoints: [0.0, 0.0, 0.0, 12.0, 0.0, 1.0, 20.0, 4.0, 1.0]\n")
    extra = {"los_guidance": ["--params-file", str(short)]}
    procs = {name: subprocess.Popen([str(BIN / name), "--ros-args", "--params-file", params, *extra.get(name, [])],
                                    env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
             for name in ("fsmc_controller", "los_guidance", "plant_sim")}
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node("listener", context=ctx)
    seen = []
    node.create_subscription(JointState, "guidance/status", lambda m: seen.append(list(m.position)), qos.DATA)
    try:
        end = time.monotonic() + 120.0
        while time.monotonic() < end and not (seen and seen[-1][3] > 0.5):
            _spin(node, ctx)
            assert all(p.poll() is None for p in procs.values()), {n: p.poll() for n, p in procs.items()}
        assert seen and seen[-1][3] > 0.5, f"mission not complete; last status {seen[-1:] }"
        targets = [int(s[0]) for s in seen]
        assert targets == sorted(targets) and targets[-1] == 3
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        for p in procs.values():
            p.send_signal(signal.SIGINT)
        outs = {n: p.communicate(timeout=30)[0] for n, p in procs.items()}
    for name, p in procs.items():
        assert p.returncode == 0, (name, outs[name][-2000:])
        assert "Traceback" not in outs[name]
    assert "timeouts': 0" in outs["plant_sim"] or "'timeouts': 0" in outs["plant_sim"], outs["plant_sim"][-1000:]


_executors = {}


def _spin(node, ctx):
    from rclpy.executors import SingleThreadedExecutor
    ex = _executors.get(id(ctx))
    if ex is None:
        ex = _executors[id(ctx)] = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
    ex.spin_once(timeout_sec=0.1)
