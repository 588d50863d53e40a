"""Helpers for tests that create ROS nodes: every test gets its own context and DDS domain."""
import collections
import itertools
import os

import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)

_ids = itertools.count()


def domain_range():
    """The DDS domain ids this suite may use: AUV_FSMC_TEST_DOMAINS="lo-hi" (inclusive) when the
    caller sets it, so parallel suites on one machine can be given disjoint ranges; else 1-100
    (runs lease 215-232: auv_fsmc/nodes/isolation.py)."""
    from auv_fsmc.nodes.isolation import parse_domain_range
    return parse_domain_range(os.environ.get("AUV_FSMC_TEST_DOMAINS", "1-100"), "AUV_FSMC_TEST_DOMAINS")


_leases = collections.deque()
KEEP = 8        # the domains this process holds at once: its latest ones (a test may take two)


def fresh_domain_id():
    """A domain id for this test alone, within domain_range(): spread by process id so that parallel runs start
    apart, and leased (nodes/isolation.py's DomainLease, a flock under its lock directory) so that no other
    process that leases domains (another test suite, a mission_runner given this range) uses it while this
    process holds it. A process holds its latest KEEP ids and takes one of those again only when every other
    id of the range is held (a range smaller than KEEP): then its oldest."""
    from auv_fsmc.nodes.isolation import DomainLease, NoFreeDomain
    lo, hi = domain_range()
    n = hi - lo + 1
    start = (os.getpid() * 7 + next(_ids)) % n
    for attempt in range(2):
        for k in range(n):
            d = lo + (start + k) % n
            try:
                lease = DomainLease.take(d)
            except NoFreeDomain:
                continue
            _leases.append(lease)
            while len(_leases) > KEEP:
                _leases.popleft().release()
            return d
        mine = [x for x in _leases if lo <= x.domain_id <= hi]
        if not mine:
            break
        _leases.remove(mine[0])       # this process's oldest in the range: free it for the next pass
        mine[0].release()
    raise NoFreeDomain(f"every test domain {lo}-{hi} is held by another process (AUV_FSMC_TEST_DOMAINS)")


class RosContext:
    def __init__(self):
        self.domain_id = fresh_domain_id()
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self.domain_id)

    def shutdown(self):
        rclpy.try_shutdown(context=self.context)


@pytest.fixture
def ros():
    ctx = RosContext()
    yield ctx
    ctx.shutdown()


def record_mission(tmp_path_factory, params="paper_disturbed.yaml", overrides=None, executor="auto"):
    """One recorded lock-step mission in its own context: (bag path, SimResult, published counts)."""
    from auv_fsmc.core.paths import config_dir
    from auv_fsmc.apps.mission_runner import Mission
    ctx = RosContext()
    out = tmp_path_factory.mktemp("rec") / "bag" / "bag_0.mcap"
    m = Mission(config_dir() / params, overrides, context=ctx.context, record=out, executor=executor)
    try:
        res = m.run(wall_limit=120.0)
        return out, res, m._published()
    finally:
        m.destroy()
        ctx.shutdown()


def start_nodes(names, domain, *ros_args):
    """The package's console scripts `names` as processes on `domain` (discovery on this machine),
    each with `--ros-args *ros_args`: {name: Popen}."""
    import subprocess
    import sys
    from pathlib import Path
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    bin_dir = Path(sys.executable).parent
    return {n: subprocess.Popen([str(bin_dir / n), "--ros-args", *map(str, ros_args)], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) for n in names}


def output_or_stacks(p, timeout):
    """A stopped process's output; one still running after timeout [s] fails with what says why: its threads'
    signal masks, its unix sockets' queues (the nodes' signal wakeup socket among them: a byte queued there is a
    signal that came), every thread's native stack (gdb, where installed: a thread blocked in C with the GIL held
    shows there) and every Python stack (SIGABRT, on which faulthandler, which the EventsExecutor enables in the
    nodes, prints them without needing the GIL)."""
    import signal
    import subprocess
    try:
        return p.communicate(timeout=timeout)[0]
    except subprocess.TimeoutExpired:
        masks, queues, native = _signal_masks(p.pid), _unix_queues(p.pid), _native_stacks(p.pid)
        p.send_signal(signal.SIGABRT)
        out = p.communicate(timeout=30)[0] or ""
        raise AssertionError(f"{p.args[0]} still running {timeout:g} s after SIGINT; its threads' signal masks "
                             f"(/proc):\n{masks}\nits unix sockets (ss: state, receive and send queues):\n{queues}"
                             f"\nits native stacks (gdb):\n{native}\nits stacks on SIGABRT:\n{out[-8000:]}") from None


def _unix_queues(pid):
    """The unix sockets of process pid with their receive and send queues (`ss -xp`), or why not."""
    import subprocess
    try:
        out = subprocess.run(["ss", "-xp"], capture_output=True, text=True, timeout=20).stdout
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"(ss: {exc})"
    return "\n".join(" ".join(line.split()[:4]) + " " + line.split()[-1] for line in out.splitlines()
                     if f"pid={pid}," in line) or "(none)"


def _native_stacks(pid, frames=12, limit=12000):
    """Every thread's innermost native frames of process pid (gdb attached in batch mode), or why not."""
    import shutil
    import subprocess
    if not shutil.which("gdb"):
        return "(no gdb)"
    try:
        out = subprocess.run(["gdb", "-p", str(pid), "-batch", "-nx", "-ex", "set pagination off",
                              "-ex", f"thread apply all bt {frames}"], capture_output=True, text=True,
                             timeout=90).stdout
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"(gdb: {exc})"
    lines = [line[:200] for line in out.splitlines() if line.startswith(("Thread ", "#"))]
    return "\n".join(lines)[:limit] or "(gdb printed no stack)"


def _signal_masks(pid):
    """Per thread of process pid: its name and its blocked, ignored, caught and pending signals (hex masks)."""
    import glob
    lines = []
    for status in sorted(glob.glob(f"/proc/{pid}/task/*/status")):
        try:
            fields = dict(line.split(":", 1) for line in open(status) if ":" in line)
        except OSError:
            continue
        lines.append(" ".join(f"{k}={fields.get(k, '?').strip()}" for k in ("Name", "SigBlk", "SigIgn", "SigCgt",
                                                                            "SigPnd", "ShdPnd")))
    return "\n".join(lines) or "(none readable)"


def stop_nodes(procs, timeout=60):
    """SIGINT each process and collect its output: {name: output}; each must exit 0, no traceback."""
    import signal
    for p in procs.values():
        p.send_signal(signal.SIGINT)
    outs = {n: output_or_stacks(p, timeout) for n, p in procs.items()}
    for n, p in procs.items():
        assert p.returncode == 0 and "Traceback" not in outs[n], (n, outs[n][-2000:])
    return outs
