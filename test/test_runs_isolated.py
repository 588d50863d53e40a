"""Side-by-side runs: each mission_runner on a DDS domain of its own, in a folder of its own,
with results identical to a run alone; a run that shares its domain with foreign nodes refuses."""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from nav_msgs.msg import Odometry  # noqa: E402

from auv_fsmc.core.paths import config_dir  # noqa: E402
from auv_fsmc.core.scenario import Scenario  # noqa: E402
from auv_fsmc.core.simulator import simulate  # noqa: E402
from auv_fsmc.nodes.isolation import DomainLease, NoFreeDomain, claim_out_dir, new_run_dir  # noqa: E402
from auv_fsmc.recording.reader import read_bag  # noqa: E402
from rosutil import RosContext, fresh_domain_id  # noqa: E402

BIN = Path(sys.executable).parent
pytestmark = [pytest.mark.ros, pytest.mark.slow]
DOF = ("surge", "heave", "yaw")


def runner(cwd, *args, domain=None):
    env = {k: v for k, v in os.environ.items() if k != "ROS_DOMAIN_ID"}   # a user's default shell
    if domain is not None:
        env["ROS_DOMAIN_ID"] = str(domain)
    return subprocess.Popen([str(BIN / "mission_runner"), "--quiet", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def metrics_of(run_dir):
    (m,) = json.loads((run_dir / "report" / "metrics.json").read_text())
    return {k: v for k, v in m.items() if k not in ("log", "label")}


def test_two_runs_at_once_both_complete_as_a_run_alone(tmp_path):
    procs = [runner(tmp_path), runner(tmp_path)]          # same directory, same second, default domain
    outs = [p.communicate(timeout=300) for p in procs]
    for p, (o, e) in zip(procs, outs):
        assert p.returncode == 0, o + e
        assert "mission complete" in o and "isolated" in e
    dirs = sorted((tmp_path / "runs").iterdir())
    assert len(dirs) == 2, dirs                            # two folders, never one shared
    domains = {e.split("ROS domain ")[1].split()[0] for _, e in outs}
    assert len(domains) == 2
    a, b = (metrics_of(d) for d in dirs)
    assert a == b                                         # lock-step: bit-identical runs
    core_run = simulate(Scenario.from_params_file(config_dir() / "paper.yaml"))
    core = core_run.metrics()
    assert a["complete"] and a["steps"] == core["steps"]
    for dof in DOF:
        for k, v in core[dof].items():
            assert a[dof][k] == pytest.approx(v, rel=1e-6, abs=1e-9), (dof, k)
    assert [w["waypoint"] for w in a["waypoint_arrivals"]] == [w["waypoint"] for w in core["waypoint_arrivals"]]
    for d in dirs:                                        # only this run's messages: stamps never go back
        bag = read_bag(d / "bag")
        from rclpy.serialization import deserialize_message
        stamps = [deserialize_message(m.data, Odometry).header.stamp for m in bag.messages if m.topic == "/odom"]
        ns = [s.sec * 10**9 + s.nanosec for s in stamps]
        assert ns == sorted(set(ns))
        # the steps of the run, and at most the state after the last command
        assert ns[:core["steps"]] == [round(t * 1e9) for t in core_run.t] and len(ns) <= core["steps"] + 1


def _foreign_odometry(domain):
    """A hand-started node publishing odometry on `domain`, as a user's simulator would."""
    ctx = RosContext.__new__(RosContext)
    ctx.domain_id, ctx.context = domain, rclpy.Context()
    rclpy.init(context=ctx.context, domain_id=domain)
    node = rclpy.create_node("foreign_plant", context=ctx.context)
    from auv_fsmc.wire import qos
    pub = node.create_publisher(Odometry, "odom", qos.DATA)
    return ctx, node, pub


def _spin_publishing(node, pub, proc, seconds):
    from rclpy.executors import SingleThreadedExecutor
    ex = SingleThreadedExecutor(context=node.context)
    ex.add_node(node)
    end = time.monotonic() + seconds
    m = Odometry()
    m.pose.pose.orientation.w = 1.0
    k = 0
    while time.monotonic() < end and proc.poll() is None:
        m.header.stamp.sec = 500 + k     # far from the run's stamps: it would be rejected or misread
        pub.publish(m)
        k += 1
        ex.spin_once(timeout_sec=0.01)


def test_a_run_beside_hand_started_nodes(tmp_path):
    domain = fresh_domain_id()
    ctx, node, pub = _foreign_odometry(domain)
    try:
        iso = runner(tmp_path, "--out", str(tmp_path / "iso"), domain=domain)
        _spin_publishing(node, pub, iso, 120)
        o, e = iso.communicate(timeout=120)
        assert iso.returncode == 0, o + e                 # isolated by default: not disturbed
        core = simulate(Scenario.from_params_file(config_dir() / "paper.yaml")).metrics()
        assert metrics_of(tmp_path / "iso")["steps"] == core["steps"]
        shared = runner(tmp_path, "--out", str(tmp_path / "shared"), "--shared-domain", domain=domain)
        _spin_publishing(node, pub, shared, 120)
        o, e = shared.communicate(timeout=120)
        assert shared.returncode == 2, o + e              # refused, never a silently wrong result
        assert "another process publishes on this run's topics" in e and "/odom" in e and "Traceback" not in e
        assert not read_bag(tmp_path / "shared" / "bag").truncated     # the refused run's bag is finished
    finally:
        node.destroy_node()
        ctx.shutdown()


def test_domain_leases_and_run_folders(tmp_path, monkeypatch):
    monkeypatch.setenv("AUV_FSMC_LOCK_DIR", str(tmp_path / "locks"))
    monkeypatch.setenv("AUV_FSMC_RUN_DOMAINS", "220-221")
    a, b = DomainLease.take(), DomainLease.take()
    assert {a.domain_id, b.domain_id} == {220, 221}
    with pytest.raises(NoFreeDomain, match="220-221 are in use"):
        DomainLease.take()
    with pytest.raises(NoFreeDomain, match="ROS domain 220 is in use"):
        DomainLease.take(220)
    a.release()
    c = DomainLease.take()
    assert c.domain_id == 220                             # freed with its holder
    # a killed run frees its domain: the lock dies with the process
    code = ("import os, sys; sys.path.insert(0, %r); from auv_fsmc.nodes.isolation import DomainLease; "
            "l = DomainLease.take(); print(l.domain_id, flush=True); os.kill(os.getpid(), 9)") % str(
        Path(__file__).parents[1])
    b.release()
    c.release()
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert p.stdout.strip() == "220"
    assert DomainLease.take().domain_id == 220
    names = [new_run_dir(tmp_path / "runs", "same") for _ in range(3)]
    assert [d.name for d in names] == ["same", "same-2", "same-3"]
    (names[0] / "x").write_text("a run")
    with pytest.raises(FileExistsError, match="refusing to overwrite"):
        claim_out_dir(names[0])
    assert claim_out_dir(names[1]) == names[1]            # empty: usable
    import re
    study = new_run_dir(tmp_path / "runs", prefix="study-")
    assert re.fullmatch(r"study-\d{8}-\d{6}", study.name)


def test_progress_counts_the_waypoints_reached(ros):
    """What the progress bar shows: waypoints reached of the route's, at the sim time."""
    from auv_fsmc.apps.mission_runner import Mission
    m = Mission(config_dir() / "paper.yaml", context=ros.context)
    seen = []
    try:
        res = m.run(wall_limit=120, progress=lambda t, reached: seen.append((t, reached)))
    finally:
        m.destroy()
    reached = [r for _, r in seen]
    assert reached == sorted(reached) and reached[-1] <= len(m.guidance.g.wps) - 1   # the start is not reached
    # every arrival the run logged is counted by the time of the next report
    for i, (t_arr, _) in enumerate(res.arrivals[:-1]):
        assert any(r >= i + 1 for t, r in seen if t >= t_arr + 1.0)
    assert seen[-1][0] <= res.t[-1] + 1e-9          # never ahead of the simulation (not t_max)


@pytest.mark.parametrize("args, env, message", [
    (["--domain-id", "999"], {}, "--domain-id 999: must be 0-232"),
    (["--domain-id", "-1"], {}, "--domain-id -1: must be 0-232"),
    ([], {"AUV_FSMC_RUN_DOMAINS": "many"}, "AUV_FSMC_RUN_DOMAINS = 'many': must be 'lo-hi'"),
    ([], {"AUV_FSMC_RUN_DOMAINS": "200-300"}, "must satisfy 0 <= lo <= hi <= 232"),
    ([], {"AUV_FSMC_LOCK_DIR": "/proc/no_such_dir"}, "cannot use the lock directory /proc/no_such_dir"),
])
def test_hostile_run_options_are_refused_by_name(tmp_path, monkeypatch, capsys, args, env, message):
    from auv_fsmc.apps import mission_runner
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    monkeypatch.chdir(tmp_path)
    assert mission_runner.main(["--quiet", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_an_out_folder_holding_a_run_is_refused(tmp_path, capsys):
    from auv_fsmc.apps import mission_runner
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "metrics.json").write_text("{}")
    assert mission_runner.main(["--quiet", "--out", str(tmp_path / "old")]) == 2
    assert "refusing to overwrite a run" in capsys.readouterr().err
    assert (tmp_path / "old" / "metrics.json").read_text() == "{}"


def test_a_planted_symlink_is_never_followed_and_the_next_domain_is_taken(tmp_path, monkeypatch):
    """Another user plants domain_220.lock -> a file of yours: the lease neither truncates that
    file nor stops; it takes 221."""
    locks = tmp_path / "locks"
    locks.mkdir()
    target = tmp_path / "precious.txt"
    target.write_text("keep me")
    (locks / "domain_220.lock").symlink_to(target)
    monkeypatch.setenv("AUV_FSMC_LOCK_DIR", str(locks))
    monkeypatch.setenv("AUV_FSMC_RUN_DOMAINS", "220-221")
    lease = DomainLease.take()
    try:
        assert lease.domain_id == 221 and target.read_text() == "keep me"
    finally:
        lease.release()


def test_the_lock_directory_is_left_as_it_is_and_an_empty_value_is_unset(tmp_path, monkeypatch):
    import stat
    from auv_fsmc.nodes.isolation import lock_dir
    mine = tmp_path / "mine"
    mine.mkdir(mode=0o755)
    os.chmod(mine, 0o755)
    monkeypatch.setenv("AUV_FSMC_LOCK_DIR", str(mine))
    assert lock_dir() == mine and stat.S_IMODE(mine.stat().st_mode) == 0o755      # never chmod 1777 on yours
    monkeypatch.setenv("AUV_FSMC_LOCK_DIR", "")
    assert lock_dir() != Path(".") and lock_dir().is_absolute()
    fresh = tmp_path / "fresh"
    monkeypatch.setenv("AUV_FSMC_LOCK_DIR", str(fresh))
    assert stat.S_IMODE(lock_dir().stat().st_mode) == 0o1777                      # one it makes is shared


@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to act as a second user")
def test_a_second_users_run_is_not_blocked_by_the_first_users_lock_files(monkeypatch):
    """Root's run made the lock files; the user 'nobody' (a forked child that drops to it) then
    leases a domain beside it (it used to stop at the first EACCES), and a lock file nobody
    cannot open at all is passed over."""
    import pwd
    import shutil
    import tempfile
    try:
        nobody = pwd.getpwnam("nobody")
    except KeyError:
        pytest.skip("no user 'nobody' on this machine")
    base = Path(tempfile.mkdtemp(prefix="auv_fsmc_users_", dir="/tmp"))
    os.chmod(base, 0o755)
    locks = base / "locks"
    monkeypatch.setenv("AUV_FSMC_LOCK_DIR", str(locks))
    monkeypatch.setenv("AUV_FSMC_RUN_DOMAINS", "220-222")
    held = DomainLease.take()                       # root holds 220 (its file: 0666 now, root's)
    try:
        (locks / "domain_221.lock").write_text("")
        os.chmod(locks / "domain_221.lock", 0o600)  # a lock nobody cannot open
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:                                # the child: another user on the same machine
            try:
                os.setgid(nobody.pw_gid)
                os.setuid(nobody.pw_uid)
                lease = DomainLease.take()
                os.write(w, str(lease.domain_id).encode())
            except BaseException as exc:            # noqa: BLE001 - reported to the parent
                os.write(w, f"error {exc}".encode())
            finally:
                os._exit(0)
        os.close(w)
        os.waitpid(pid, 0)
        got = os.read(r, 1000).decode()
        os.close(r)
        assert got == "222", got
    finally:
        held.release()
        shutil.rmtree(base, ignore_errors=True)


def test_a_test_domain_held_by_another_process_is_never_taken(tmp_path, monkeypatch):
    """fresh_domain_id leases its domain: one that another holder has is never taken (in a range smaller than
    the ids a process keeps, it takes its own oldest again), and with every domain held elsewhere it says so
    instead of sharing one."""
    import rosutil
    monkeypatch.setenv("AUV_FSMC_LOCK_DIR", str(tmp_path / "locks"))
    monkeypatch.setenv("AUV_FSMC_TEST_DOMAINS", "228-230")
    others = [DomainLease.take(229)]       # another run's lease (a second open file: flock keeps them apart)

    def release_mine():                     # the leases this test made (the deque may have dropped older ones)
        for lease in [x for x in rosutil._leases if 228 <= x.domain_id <= 230]:
            rosutil._leases.remove(lease)
            lease.release()
    try:
        got = [fresh_domain_id() for _ in range(5)]
        assert 229 not in got and set(got) == {228, 230}, got
        release_mine()
        others += [DomainLease.take(228), DomainLease.take(230)]
        with pytest.raises(NoFreeDomain, match="228-230 is held"):
            fresh_domain_id()
    finally:
        for o in others:
            o.release()
        release_mine()
