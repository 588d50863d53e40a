"""Faults during a mission: a lossy, late odometry link; a controller killed and restarted;
a controller too slow for real time."""
import ast
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from auv_fsmc.core.paths import config_dir  # noqa: E402
from auv_fsmc.core.scenario import Scenario  # noqa: E402
from auv_fsmc.core.simulator import simulate  # noqa: E402
from auv_fsmc.wire import qos  # noqa: E402
from auv_fsmc.nodes.fault_relay import FaultRelay  # noqa: E402
from auv_fsmc.nodes.fsmc_controller import FsmcControllerNode  # noqa: E402
from auv_fsmc.nodes.los_guidance import LosGuidanceNode  # noqa: E402
from auv_fsmc.nodes.plant_sim import PlantSim  # noqa: E402
from auv_fsmc.apps.run_recorder import RunRecorder  # noqa: E402
from auv_fsmc.nodes.runtime import make_executor  # noqa: E402
from rosutil import fresh_domain_id, output_or_stacks  # noqa: E402

BIN = Path(sys.executable).parent
PARAMS = str(config_dir() / "paper.yaml")
pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_lossy_late_odometry_link_in_lockstep(ros, tmp_path):
    """20 % of odom dropped at random and the rest 50 ms late: lock-step re-sends what was lost, so the
    paper's route is flown exactly as without faults (the core's series), only slower. The first 80 s of
    it (three waypoints): each lost message costs a resend period of 0.1 s and each delivered one 50 ms,
    so the whole route took 160 s of the suite."""
    args = ["--ros-args", "--params-file", PARAMS]
    short = tmp_path / "t_max.yaml"          # a params file's node entry wins over -p: the override is a file too
    short.write_text("plant_sim:\n  ros__parameters:\n    t_max: 80.0\n")
    plant = PlantSim(context=ros.context, cli_args=args + ["--params-file", str(short), "-r", "odom:=odom_raw"])
    relay = FaultRelay(context=ros.context, cli_args=["--ros-args", "-p", "drop:=0.2", "-p", "delay:=0.05"])
    guid = LosGuidanceNode(context=ros.context, cli_args=args)
    ctrl = FsmcControllerNode(context=ros.context, cli_args=args)
    rec = RunRecorder(context=ros.context)
    nodes = [plant, relay, guid, ctrl, rec]
    ex = make_executor(context=ros.context)
    for n in nodes:
        ex.add_node(n)
    try:
        end = time.monotonic() + 400
        while not plant.finished and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        for _ in range(40):
            ex.spin_once(timeout_sec=0.02)
    finally:
        ex.shutdown()
        for n in nodes:
            n.destroy_node()
    assert plant.finished
    assert relay.counts["dropped"] > 0.15 * relay.counts["in"]
    assert plant.stats["resends"] >= relay.counts["dropped"] * 0.5 and plant.stats["timeouts"] == 0
    res = rec.log.to_result()
    core = simulate(Scenario.from_params_file(PARAMS, {"plant_sim": {"t_max": 80.0}}))
    assert [k for _, k in res.arrivals] == [k for _, k in core.arrivals] == [1, 2, 3]
    assert res.nav.shape == core.nav.shape
    np.testing.assert_allclose(res.nav, core.nav, rtol=0, atol=1e-9)


def _spawn(name, domain, tmp=None, **params):
    """A console script on `domain`, with the paper's params file and `params` on top (node-specific
    entries of a params file win over `-p`, so the overrides come as a second file)."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    args = ["--params-file", PARAMS]
    if params:
        import yaml
        f = Path(tmp) / f"{name}_overrides.yaml"
        f.write_text(yaml.safe_dump({name: {"ros__parameters": params}}))
        args += ["--params-file", str(f)]
    return subprocess.Popen([str(BIN / name), "--ros-args", *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


class Listener:
    def __init__(self, domain):
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node("listener", context=self.ctx)
        self.status, self.diag = [], {}
        self.node.create_subscription(JointState, "guidance/status", lambda m: self.status.append(list(m.position)),
                                      qos.DATA)
        self.node.create_subscription(DiagnosticArray, "diagnostics", self._on_diag, 10)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)

    def _on_diag(self, m):
        for st in m.status:
            self.diag[st.name] = {kv.key: kv.value for kv in st.values}

    def spin_until(self, pred, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end and not pred():
            self.ex.spin_once(timeout_sec=0.05)
        return pred()

    def close(self):
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)


def assert_no_traceback(outs):
    """No process printed a traceback; the failure shows each traceback whole."""
    bad = [o[o.index("Traceback"):][:4000] for o in outs if "Traceback" in o]
    assert not bad, "\n----\n".join(bad)


def _stop(procs, state=None):
    """SIGINT the processes still running and collect every output; a process that does not stop fails, its
    message led by state() (what the test had seen: a stop that fails must not hide how the run went)."""
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    try:
        return [output_or_stacks(p, 30) for p in procs]
    except AssertionError as exc:
        if state is None:
            raise
        raise AssertionError(f"{state()}\n{exc}") from None


def test_controller_killed_and_restarted_mid_mission(tmp_path):
    domain = fresh_domain_id()
    lis = Listener(domain)
    plant = _spawn("plant_sim", domain, tmp_path, command_timeout=0.3)
    guid = _spawn("los_guidance", domain)
    ctrl = _spawn("fsmc_controller", domain)
    procs = [plant, guid]
    try:
        # fly to past the second waypoint, then kill the controller outright
        assert lis.spin_until(lambda: lis.status and lis.status[-1][0] >= 3, 120), "no progress"
        ctrl.send_signal(signal.SIGKILL)
        ctrl.communicate(timeout=10)
        # while it is gone the plant steps with zero wrench after each timeout
        assert lis.spin_until(lambda: int(lis.diag.get("/plant_sim", {}).get("timeouts", "0")) >= 3, 30)
        ctrl2 = _spawn("fsmc_controller", domain)
        procs.append(ctrl2)
        assert lis.spin_until(lambda: lis.status and lis.status[-1][3] > 0.5, 180), "mission not completed"
    finally:
        outs = _stop(procs, lambda: f"last route status {lis.status[-1:]}; plant diagnostics "
                                    f"{lis.diag.get('/plant_sim')}; controller diagnostics "
                                    f"{lis.diag.get('/fsmc_controller')}")
        lis.close()
    targets = [int(s[0]) for s in lis.status]
    assert targets == sorted(targets) and targets[-1] == 6
    assert_no_traceback(outs)


def test_realtime_plant_never_waits_for_a_slow_controller(tmp_path):
    """Real time at 20 ms steps, a controller that needs 60 ms per command: the plant keeps
    stepping on the wall clock and counts the steps whose command had not come."""
    domain = fresh_domain_id()
    lis = Listener(domain)
    plant = _spawn("plant_sim", domain, tmp_path, time_mode="realtime", real_time_factor=5.0, command_timeout=0.5)
    guid = _spawn("los_guidance", domain)
    ctrl = _spawn("fsmc_controller", domain, tmp_path, extra_latency=0.06)
    procs = [plant, guid, ctrl]
    try:
        ok = lis.spin_until(lambda: int(lis.diag.get("/plant_sim", {}).get("steps", "0")) >= 150, 60)
        d = dict(lis.diag.get("/plant_sim", {}))
    finally:
        outs = _stop(procs)
        lis.close()
    assert ok, d
    # the counts from the lines the plant and the controller print when they stop, at the same
    # moment (the controller's 1 Hz diagnostics may not have gone out yet when a loaded machine
    # started it late)
    def stopped(out, name):
        line = next(x for x in out.splitlines() if f"[{name}] stopped" in x)
        return ast.literal_eval(line.split(": ", 1)[1])
    d, c = stopped(outs[0], "plant_sim"), stopped(outs[2], "fsmc_controller")
    steps, missed, commands = int(d["steps"]), int(d["missed"]), int(c["commands"])
    assert steps >= 150
    assert missed > steps // 2            # most steps went ahead without the answer to the last odom
    assert commands < steps               # the plant did not wait for the controller


class ModeListener(Listener):
    """A Listener that keeps every mode the controller reported, in order."""

    def __init__(self, domain):
        super().__init__(domain)
        self.modes = []

    def _on_diag(self, m):
        super()._on_diag(m)
        mode = self.diag.get("/fsmc_controller", {}).get("mode")
        if mode and (not self.modes or self.modes[-1] != mode):
            self.modes.append(mode)


def test_guidance_killed_and_restarted_while_the_controller_times_out_first(tmp_path):
    """The controller's input_timeout (0.5 s) fires before the plant's command timeout: it gives
    the safe action and answers each odometry at once; once the guidance is back it tracks again
    (it used to stay in the safe action to t_max) and the route goes on."""
    domain = fresh_domain_id()
    lis = ModeListener(domain)
    # while the controller answers at once (safe action) lock-step races ahead: no t_max in reach
    plant = _spawn("plant_sim", domain, tmp_path, t_max=1e6)
    guid = _spawn("los_guidance", domain)
    ctrl = _spawn("fsmc_controller", domain, tmp_path, input_timeout=0.5)   # < the plant's command_timeout 1 s
    procs = [plant, ctrl]
    try:
        assert lis.spin_until(lambda: lis.status and lis.status[-1][0] >= 3, 120), "no progress"
        guid.send_signal(signal.SIGKILL)
        guid.communicate(timeout=10)
        assert lis.spin_until(lambda: "safe" in lis.modes, 20), lis.modes
        safe_at = int(lis.diag["/fsmc_controller"]["safe_commands"])
        n_status = len(lis.status)
        guid2 = _spawn("los_guidance", domain)
        procs.append(guid2)
        assert lis.spin_until(lambda: lis.modes[-1] == "tracking" and len(lis.status) > n_status + 50, 60), lis.modes
        assert lis.spin_until(lambda: int(lis.diag["/fsmc_controller"]["commands"]) > safe_at + 100, 30)
    finally:
        outs = _stop(procs)
        lis.close()
    # (a discovery hiccup while the new guidance joins may show a brief no_odom on the way)
    assert "tracking" in lis.modes[lis.modes.index("safe"):] and lis.modes[-1] == "tracking"
    assert_no_traceback(outs)


def test_realtime_guidance_stopped_for_two_seconds_gives_the_safe_action(tmp_path):
    """Real time at 10 Hz: the odometry stays fresh while the guidance is stopped (SIGSTOP) for 2 s;
    the controller still notices the missing references, gives the safe action, says so on
    diagnostics, and tracks again when the guidance continues."""
    from nav_msgs.msg import Odometry
    domain = fresh_domain_id()
    lis = ModeListener(domain)
    heard = []          # wall times the odometry reached this process: a stalled plant shows here
    lis.node.create_subscription(Odometry, "odom", lambda m: heard.append(time.monotonic()), qos.DATA)
    plant = _spawn("plant_sim", domain, tmp_path, time_mode="realtime", command_timeout=0.5)
    guid = _spawn("los_guidance", domain)
    ctrl = _spawn("fsmc_controller", domain, tmp_path, input_timeout=0.5)
    procs = [plant, guid, ctrl]
    try:
        assert lis.spin_until(lambda: lis.modes and lis.modes[-1] == "tracking", 30), lis.modes
        lis.spin_until(lambda: False, 1.0)
        guid.send_signal(signal.SIGSTOP)
        t_stop = time.monotonic()
        lis.spin_until(lambda: False, 2.0)
        stopped = list(lis.modes)
        guid.send_signal(signal.SIGCONT)
        assert lis.spin_until(lambda: lis.modes[-1] == "tracking" and len(lis.modes) > len(stopped), 10), lis.modes
    finally:
        outs = _stop(procs)
        lis.close()
    during = [t for t in heard if t >= t_stop - 0.5]
    gap = max(np.diff(during), default=float("inf"))
    tails = ["\n".join(o.splitlines()[-4:]) for o in outs]      # the nodes' last words: their stats
    assert stopped[-1] == "safe", (stopped, f"largest odom gap heard here {gap:.3f} s", tails)
    assert_no_traceback(outs)


def test_lockstep_waits_for_a_stopped_guidance_instead_of_flying_on(tmp_path):
    """Lock-step, the guidance stopped (SIGSTOP) for 2 s of wall time: sim time barely moves (the
    plant's command timeouts, 0.1 s of sim each), because the controller's input_timeout runs on sim
    time; it used to fly 23 s of simulated safe action. Continued, the route is flown on."""
    from rosgraph_msgs.msg import Clock
    domain = fresh_domain_id()
    lis = Listener(domain)
    clock, heard = [], []        # sim times of /clock, and the wall time each new one was taken from the queue

    def on_clock(m):
        t = m.clock.sec + m.clock.nanosec * 1e-9
        if not clock or t > max(clock):          # the plant re-sends an unanswered step's /clock: not new
            heard.append(time.monotonic())
        clock.append(t)
    lis.node.create_subscription(Clock, "/clock", on_clock, qos.DATA)
    plant = _spawn("plant_sim", domain, tmp_path, t_max=1e6)
    guid = _spawn("los_guidance", domain)
    ctrl = _spawn("fsmc_controller", domain)
    procs = [plant, guid, ctrl]
    try:
        assert lis.spin_until(lambda: lis.status and lis.status[-1][0] >= 3 and clock, 120), "no progress"
        guid.send_signal(signal.SIGSTOP)
        # what was on its way arrives, and a loaded listener works off its queue: until sim time has stood still
        # for 0.5 s of wall time (the plant's command timeout, 1 s, steps it less often; a controller that flew the
        # safe action on wall time would step it continuously and it would never stand still)
        lis.spin_until(lambda: time.monotonic() - heard[-1] > 0.5, 10.0)
        t_stop = max(clock)
        lis.spin_until(lambda: False, 2.0)
        t_after = max(clock)
        guid.send_signal(signal.SIGCONT)
        assert lis.spin_until(lambda: lis.status and lis.status[-1][3] > 0.5, 180), "mission not completed"
    finally:
        guid.send_signal(signal.SIGCONT)             # a stopped process would never take the SIGINT
        outs = _stop(procs)
        lis.close()
    assert t_after - t_stop <= 0.5, (t_stop, t_after)
    last = lis.status[-1]
    assert last[4] == 5 and last[5] == 0                 # every waypoint reached, none missed
    assert_no_traceback(outs)
