"""Shared fixtures. Tests that create ROS nodes get their own domain id (see ros_env)."""
import os

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

# Cross-process discovery must stay on this machine, whatever the environment says.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"

try:
    from rosutil import ros  # noqa: F401  (fixture)
except Exception:  # pragma: no cover - rclpy missing: ROS tests skip themselves
    pass
