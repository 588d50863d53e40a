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


def record_mission(tmp_path_factory, params="paper_disturbed.yaml", overrides=None):
    """One recorded lock-step mission in its own context: (bag path, SimResult, published counts)."""
    from auv_fsmc.core.paths import config_dir
    from auv_fsmc.nodes.mission_runner import Mission
    ctx = RosContext()
    out = tmp_path_factory.mktemp("rec") / "bag" / "bag_0.mcap"
    m = Mission(config_dir() / params, overrides, context=ctx.context, record=out)
    try:
        res = m.run(wall_limit=120.0)
        return out, res, m._published()
    finally:
        m.destroy()
        ctx.shutdown()
