"""How a node process stops: SIGINT and SIGTERM end it cleanly and soon, through a thread of their own
(nodes/runtime.py's stop_on_signals); one that still hangs after its grace says where and exits 1."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("rclpy", exc_type=ImportError)
from rosutil import fresh_domain_id  # noqa: E402

BIN = Path(sys.executable).parent
pytestmark = [pytest.mark.ros]


def _env():
    return dict(os.environ, ROS_DOMAIN_ID=str(fresh_domain_id()), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_spinning_node_stops_on_a_signal_with_code_0_and_its_stop_line(sig):
    """plant_sim steps lock-step with nobody answering (its watchdog timer fires every 20 ms, so the executor
    is always busy): the signal still ends it, with its statistics line and code 0."""
    p = subprocess.Popen([str(BIN / "plant_sim"), "--ros-args", "-p", "command_timeout:=0.05"], env=_env(),
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        time.sleep(3.0)
        assert p.poll() is None
        p.send_signal(sig)
        out = p.communicate(timeout=30)[0]
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 0, out[-2000:]
    assert "[plant_sim] stopped at t = " in out and "Traceback" not in out


def test_a_process_that_hangs_after_the_signal_prints_its_stacks_and_exits_1():
    """A main thread stuck where no Python-level handler runs (here: a lock it already holds) is not waited for
    forever: after the grace every thread's stack is printed, and the code is 1."""
    code = ("import threading, rclpy; from auv_fsmc.nodes.runtime import stop_on_signals; rclpy.init(); "
            "stop_on_signals(0.5); "
            "print('ready', flush=True); lock = threading.Lock(); lock.acquire(); lock.acquire()")
    p = subprocess.Popen([sys.executable, "-c", code], env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    try:
        assert p.stdout.readline().strip() == "ready"
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 1, err
    assert "SIGINT: stopping" in err and "Timeout (0:00:00.500000)!" in err
    assert 'File "<string>", line 1' in err        # the main thread's stack, where it hangs


def test_a_node_started_with_the_stop_signals_blocked_still_stops_on_them():
    """A blocked signal mask survives exec: a node started by a parent that blocks SIGINT and SIGTERM (a
    supervisor, or a fork from a thread that had them blocked) would never see them. The node unblocks them."""
    stops = {signal.SIGINT, signal.SIGTERM}
    p = subprocess.Popen([str(BIN / "fsmc_controller")], env=_env(), stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True,
                         preexec_fn=lambda: signal.pthread_sigmask(signal.SIG_BLOCK, stops))
    try:
        time.sleep(3.0)
        assert p.poll() is None
        p.send_signal(signal.SIGINT)
        out = p.communicate(timeout=30)[0]
    finally:
        if p.poll() is None:
            p.kill()
            out = p.communicate()[0]
    assert p.returncode == 0, out[-2000:]
    assert "[fsmc_controller] stopped: " in out and "Traceback" not in out


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_node_whose_output_no_one_reads_any_more_still_stops_with_code_0(sig):
    """Its supervisor's or terminal's end of the output pipe is gone (a `| head`, a log reader that died): the
    node's last lines raise BrokenPipeError; the node stops anyway, with code 0 (it used to run on forever: its
    signal thread died on its "stopping" line before it shut rclpy down)."""
    p = subprocess.Popen([str(BIN / "fsmc_controller")], env=_env(), stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT)
    try:
        assert b"mode fsmc" in p.stdout.readline()      # up: its first line
        p.stdout.close()                                 # no one reads its output any more
        p.send_signal(sig)
        p.wait(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 0
