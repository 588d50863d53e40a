"""Run a command beside CPU hogs, as a busy CI machine or laptop runs it: `make test-under-load`.

    python bench/beside_hogs.py [--hogs 2] [-- COMMAND ...]      (default command: make test)

Starts --hogs processes that spin a core each (`python -c 'while True: pass'`), runs the command,
stops the hogs however the command ends, and prints the command's exit code and wall time. A
test that passes only on an idle machine is a defect: run this before every change that touches
anything that waits, times out or runs processes.
"""
import argparse
import subprocess
import sys
import time


def main(argv=None):
    ap = argparse.ArgumentParser(prog="beside_hogs", description=__doc__.split("\n\n")[0])
    ap.add_argument("--hogs", type=int, default=2, help="CPU-bound processes beside the command (0-64)")
    ap.add_argument("command", nargs=argparse.REMAINDER, help="the command (after --); default: make test")
    a = ap.parse_args(argv)
    if not 0 <= a.hogs <= 64:
        ap.error(f"--hogs {a.hogs}: must be 0-64")
    cmd = [c for c in a.command if c != "--"] or ["make", "test"]
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(a.hogs)]
    t0 = time.monotonic()
    try:
        rc = subprocess.call(cmd)
    finally:
        for h in hogs:
            h.kill()
            h.wait()
    wall = time.monotonic() - t0
    print(f"beside_hogs: {' '.join(cmd)} beside {a.hogs} CPU hogs: exit {rc} after {wall / 60:.1f} min", flush=True)
    return rc


if __name__ == "__main__":
    sys.exit(main())
