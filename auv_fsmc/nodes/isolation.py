"""Run isolation: each run on its own DDS domain, each run's output in its own folder.

Two runs on one machine must never hear each other (the other run's odometry would enter
this run's guidance and controller). A run takes a *lease* on a domain id from
RUN_DOMAINS, an exclusive `flock` on a file under LOCK_DIR that lasts as long as the
process holds it (and dies with the process, so a killed run frees its domain). The test
suite uses 1-100 (test/rosutil.py), hand-started nodes the environment's ROS_DOMAIN_ID
(0 by default), so runs take 215-232, the upper range that Fast DDS's port formula allows
on Linux without touching the ephemeral ports.

Watching a run live from another terminal: export the domain the run prints,
`ROS_DOMAIN_ID=<id> ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ros2 topic echo /odom`.
"""
import errno
import fcntl
import os
import tempfile
from datetime import datetime
from pathlib import Path

RUN_DOMAINS = (215, 232)
ENV_RANGE = "AUV_FSMC_RUN_DOMAINS"


class NoFreeDomain(RuntimeError):
    pass


def lock_dir():
    """One directory per machine (all users), so that runs of different users also differ."""
    d = Path(os.environ.get("AUV_FSMC_LOCK_DIR", Path(tempfile.gettempdir()) / "auv_fsmc_domains"))
    try:
        d.mkdir(mode=0o1777, exist_ok=True)
        os.chmod(d, 0o1777)
    except OSError:
        pass   # made by another user: it is usable if it is writable
    return d


def parse_domain_range(spec, name):
    """'lo-hi' (inclusive) -> (lo, hi) within the ids ROS allows, 0-232 (Fast DDS ports)."""
    try:
        lo, hi = (int(v) for v in spec.split("-"))
    except ValueError:
        raise ValueError(f"{name} = {spec!r}: must be 'lo-hi', e.g. '215-232'") from None
    if not 0 <= lo <= hi <= 232:
        raise ValueError(f"{name} = {spec!r}: must satisfy 0 <= lo <= hi <= 232")
    return lo, hi


def run_domains():
    spec = os.environ.get(ENV_RANGE)
    return parse_domain_range(spec, ENV_RANGE) if spec else RUN_DOMAINS


class DomainLease:
    """An exclusive hold on one DDS domain id for the life of this object (or the process)."""

    def __init__(self, domain_id, fd=None, isolated=True):
        self.domain_id, self._fd, self.isolated = domain_id, fd, isolated

    @classmethod
    def take(cls, domain_id=None):
        """The given domain id (locked, so that a second run asking for it is refused), or the
        first free one of run_domains()."""
        lo, hi = (domain_id, domain_id) if domain_id is not None else run_domains()
        d = lock_dir()
        for i in range(lo, hi + 1):
            path = d / f"domain_{i}.lock"
            try:
                fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
            except OSError as exc:
                raise NoFreeDomain(f"cannot use the lock directory {d}: {exc.strerror}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                os.close(fd)
                if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
                    continue
                raise
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
            return cls(i, fd)
        if domain_id is not None:
            raise NoFreeDomain(f"ROS domain {domain_id} is in use by another auv_fsmc run "
                               f"(lock {d / f'domain_{domain_id}.lock'})")
        raise NoFreeDomain(f"all run domains {lo}-{hi} are in use by other auv_fsmc runs "
                           f"(set {ENV_RANGE}=lo-hi for another range)")

    @classmethod
    def shared(cls):
        """The environment's domain, shared with whatever else runs there (no isolation)."""
        return cls(int(os.environ.get("ROS_DOMAIN_ID", "0") or 0), None, isolated=False)

    def release(self):
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()

    def describe(self):
        how = "isolated" if self.isolated else "shared with the environment"
        return (f"ROS domain {self.domain_id} ({how}); to watch it from another terminal: "
                f"ROS_DOMAIN_ID={self.domain_id} ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ros2 topic echo /odom")


def new_run_dir(base="runs", name=None, prefix=""):
    """A folder that did not exist before: base/<name, or prefix + time stamp>, or with -2, -3 ...
    when another run took that name (mkdir is atomic, so two runs in the same second differ)."""
    base = Path(base)
    base.mkdir(parents=True, exist_ok=True)
    stem = name or prefix + datetime.now().strftime("%Y%m%d-%H%M%S")
    for k in range(1, 10000):
        d = base / (stem if k == 1 else f"{stem}-{k}")
        try:
            d.mkdir()
            return d
        except FileExistsError:
            continue
    raise FileExistsError(f"no free run folder name under {base} for {stem}")


CLAIM = ".auv_fsmc_claimed"


def claim_out_dir(path):
    """An output folder given by the user: made if missing; refused if it already holds files or
    another run claimed it first. The claim is a marker file made with O_EXCL, so of two runs
    started at once on one empty folder exactly one gets it (a check of emptiness alone let three
    runs write into one folder, and one result survived)."""
    path = Path(path)
    if path.exists() and any(path.iterdir()):
        raise FileExistsError(f"{path} already holds files: refusing to overwrite a run (give a new --out)")
    path.mkdir(parents=True, exist_ok=True)
    try:
        os.close(os.open(path / CLAIM, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644))
    except FileExistsError:
        raise FileExistsError(f"{path}: another run claimed it first (give a new --out)") from None
    return path
