"""Shared fixtures. Tests that create ROS nodes get their own domain id (see ros_env)."""
import os

import pytest

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
