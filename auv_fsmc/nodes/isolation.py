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
import stat
import tempfile
from datetime import datetime
from pathlib import Path

RUN_DOMAINS = (215, 232)
ENV_RANGE = "AUV_FSMC_RUN_DOMAINS"


class NoFreeDomain(RuntimeError):
    pass


def lock_dir():
    """One directory per machine (all users), so that runs of different users also differ:
    AUV_FSMC_LOCK_DIR (an empty value is unset), else <tmp>/auv_fsmc_domains. Only a directory
    this call creates is made world-writable (sticky, 1777); an existing one is left as it is."""
    d = Path(os.environ.get("AUV_FSMC_LOCK_DIR") or Path(tempfile.gettempdir()) / "auv_fsmc_domains")
    try:
        d.mkdir(mode=0o1777)
        os.chmod(d, 0o1777)       # mkdir's mode is cut by the umask
    except FileExistsError:
        pass                      # made before (by another user, or yours): usable if it is writable
    except OSError:
        pass
    return d


def _open_lock(path):
    """A descriptor to flock for `path`, or None when this user cannot use it: never through a
    symlink (another user could plant one at a file of yours: O_NOFOLLOW), never a non-regular
    file, read-only when the file is another user's (flock needs no write access; a 0644 lock of
    another user's run no longer blocks every later domain)."""
    flags = os.O_CREAT | os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0)
    for mode in (os.O_RDWR, os.O_RDONLY):
        try:
            fd = os.open(path, mode | flags, 0o666)
        except PermissionError:
            continue
        except OSError as exc:
            if exc.errno in (errno.ELOOP, errno.EISDIR, errno.ENXIO, errno.EOPNOTSUPP):
                return None       # a symlink, directory, device or socket planted there: not ours
            raise
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            os.close(fd)
            return None
        if st.st_uid == os.geteuid():
            try:
                os.fchmod(fd, 0o666)      # the next user's run may open it too
            except OSError:
                pass
        return fd
    return None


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
        unusable = []
        for i in range(lo, hi + 1):
            path = d / f"domain_{i}.lock"
            try:
                fd = _open_lock(path)
            except OSError as exc:
                raise NoFreeDomain(f"cannot use the lock directory {d}: {exc.strerror}") from None
            if fd is None:
                unusable.append(i)
                continue
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                os.close(fd)
                if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
                    continue
                raise
            try:                  # the holder's PID, for a person looking at the lock (if writable)
                os.ftruncate(fd, 0)
                os.write(fd, f"{os.getpid()}\n".encode())
            except OSError:
                pass
            return cls(i, fd)
        if unusable and len(unusable) == hi - lo + 1:
            raise NoFreeDomain(f"no lock file of domains {lo}-{hi} under {d} is usable by this user "
                               "(symlinks or files of another user)")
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
