"""Helpers for tests that create ROS nodes: every test gets its own context and DDS domain."""
import itertools
import os

import pytest

rclpy = pytest.importorskip("rclpy")

_ids = itertools.count()


def fresh_domain_id():
    """A domain id for this test alone: spread by process id so that parallel runs differ."""
    return 1 + (os.getpid() * 7 + next(_ids)) % 100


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
