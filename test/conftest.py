"""Shared fixtures and the suite's rules for ROS.

- Tests that create ROS nodes get their own domain id (rosutil.fresh_domain_id) and discovery
  stays on this machine.
- Without rclpy the ROS-free core tests still run and the ROS tests skip; with
  AUV_FSMC_REQUIRE_ROS=1 (what .ci/run sets) any skipped test fails the run, so a missing
  middleware can never turn CI green by skipping.
"""
import os

import pytest

# Cross-process discovery must stay on this machine, whatever the environment says.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"

try:
    import rclpy  # noqa: F401
    HAVE_ROS = True
except ImportError:   # not installed, or installed without its middleware
    HAVE_ROS = False

if HAVE_ROS:
    from rosutil import ros  # noqa: F401  (fixture)

# Hypothesis's per-example deadline (200 ms) measures the machine, not what a property test tests:
# on a busy machine it failed test_cdr. Off for the suite (a test that is about time says so).
from hypothesis import settings as _hypothesis_settings  # noqa: E402

_hypothesis_settings.register_profile("auv_fsmc", deadline=None)
_hypothesis_settings.load_profile("auv_fsmc")

REQUIRE_ROS = os.environ.get("AUV_FSMC_REQUIRE_ROS") == "1"
_skipped = []


def pytest_collectreport(report):
    if report.skipped:
        _skipped.append(report.nodeid or "collection")


def pytest_runtest_logreport(report):
    # an expected failure (a strict xfail that records a known limitation) is reported as skipped
    # too; it ran, so it is not a skip
    if report.skipped and not hasattr(report, "wasxfail"):
        _skipped.append(report.nodeid)


def pytest_sessionfinish(session, exitstatus):
    if REQUIRE_ROS and (_skipped or not HAVE_ROS):
        what = ", ".join(_skipped[:10]) + (" ..." if len(_skipped) > 10 else "")
        print(f"\nAUV_FSMC_REQUIRE_ROS=1 but {len(_skipped)} test(s) or module(s) skipped"
              f"{'' if HAVE_ROS else ' (rclpy cannot be imported)'}: {what}")
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
