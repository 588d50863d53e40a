"""The suite's own rules: domain ranges honoured, skips refused when ROS is required, the core
tests independent of rclpy."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

TEST = Path(__file__).parent


def test_domain_ids_stay_in_the_callers_range(monkeypatch):
    """Fifty ids from a range of four are those four. The range is this process's own block of 101-212 (apart
    from the suite's 1-100 and the runs' 215-232), and its leases are given back after: a fixed 140-143, kept
    leased by a suite's process after the test, left a second suite started beside it no free id there."""
    pytest.importorskip("rclpy", exc_type=ImportError)
    import rosutil
    lo = 101 + 4 * (os.getpid() % 28)
    monkeypatch.setenv("AUV_FSMC_TEST_DOMAINS", f"{lo}-{lo + 3}")
    try:
        ids = {rosutil.fresh_domain_id() for _ in range(50)}
    finally:
        for lease in [x for x in rosutil._leases if lo <= x.domain_id <= lo + 3]:
            rosutil._leases.remove(lease)
            lease.release()
    assert ids == set(range(lo, lo + 4))
    monkeypatch.setenv("AUV_FSMC_TEST_DOMAINS", "200-300")
    with pytest.raises(ValueError, match="0 <= lo <= hi <= 232"):
        rosutil.fresh_domain_id()


def _pytest(tmp_path, env_extra, *files):
    env = {k: v for k, v in os.environ.items() if k != "AUV_FSMC_REQUIRE_ROS"}
    env.update(env_extra)
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--rootdir", str(TEST),
                           *map(str, files)], capture_output=True, text=True, cwd=TEST, env=env, timeout=300)


def test_without_rclpy_the_core_tests_run_and_ros_tests_skip(tmp_path):
    """A stand-in `rclpy` that fails to import (as the real one does without its middleware)."""
    fake = tmp_path / "rclpy"
    fake.mkdir()
    (fake / "__init__.py").write_text("raise ImportError('no middleware (test stand-in)')\n")
    env = {"PYTHONPATH": f"{tmp_path}{os.pathsep}{TEST}"}
    p = _pytest(tmp_path, env, TEST / "test_hostile_core.py", TEST / "test_cdr.py")
    assert p.returncode == 0, p.stdout + p.stderr
    assert " passed" in p.stdout and "skipped" in p.stdout
    p = _pytest(tmp_path, {**env, "AUV_FSMC_REQUIRE_ROS": "1"}, TEST / "test_hostile_core.py", TEST / "test_cdr.py")
    assert p.returncode == 1 and "AUV_FSMC_REQUIRE_ROS=1 but" in p.stdout, p.stdout


def test_required_ros_counts_a_skip_as_a_failure_but_not_a_strict_xfail(tmp_path):
    """AUV_FSMC_REQUIRE_ROS=1: a skipped test fails the run; a strict xfail (a known limitation,
    recorded so that a change shows) ran, and does not."""
    for body, code in (("import pytest\n\n\ndef test_x():\n    pytest.skip('no')\n", 1),
                       ("import pytest\n\n\n@pytest.mark.xfail(strict=True, reason='known')\ndef test_x():\n"
                        "    assert False\n", 0)):
        f = tmp_path / "test_probe.py"
        f.write_text(body)
        (tmp_path / "conftest.py").write_text((TEST / "conftest.py").read_text())
        p = _pytest(tmp_path, {"PYTHONPATH": str(TEST), "AUV_FSMC_REQUIRE_ROS": "1"}, f)
        assert p.returncode == code, p.stdout + p.stderr
