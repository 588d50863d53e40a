"""The feed-forward on the wire and the guidance's waypoint record through the real nodes:
guidance/accel reaches the controller's law (eq. 13's m_hat x_d''), in either arrival order,
a broken one costs one step's feed-forward and never a stall; the guidance's status and
diagnostics report a missed waypoint and an odometry outlier."""
import math

import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from geometry_msgs.msg import AccelStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402

from auv_fsmc.core.guidance import Reference  # noqa: E402
from auv_fsmc.nodes.fsmc_controller import FsmcControllerNode  # noqa: E402
from auv_fsmc.core.runlog import STATUS_FIELDS  # noqa: E402
from auv_fsmc.wire.messages import fill_accel, fill_odometry, fill_reference, wrench_bytes_to_tau  # noqa: E402
from test_hostile_nodes import Capture, _nav  # noqa: E402

pytestmark = pytest.mark.ros
NS = 1_000_000_000


def _ref(ns, **kw):
    return Reference(ns / NS, 0.0, 0.0, 0.5, 0.0, 0.5, 10.0, 0.0)._replace(**kw)


def _msgs(ns, ref, ff=None):
    odom = serialize_message(fill_odometry(Odometry(), _nav(ns), ns, "world", "base_link"))
    r = serialize_message(fill_reference(Odometry(), ref, ns, "world", "base_link"))
    a = None if ff is None else serialize_message(fill_accel(AccelStamped(), ref._replace(
        r_dot_d=ff[0], z_ddot_d=ff[1], u_dot_d=ff[2]), ns, "base_link"))
    return odom, r, a


@pytest.fixture
def ctrl(ros):
    c = FsmcControllerNode(context=ros.context, parameter_overrides=[Parameter("mode", value="smc_tanh")])
    sent = []
    c._send = lambda pub, data: sent.append((pub.topic_name, data))
    c.sent = sent
    yield c
    c.destroy_node()


def _cmd(c):
    cmds = [d for t, d in c.sent if t.endswith("cmd_wrench")]
    c.sent.clear()
    return [wrench_bytes_to_tau(d)[2] for d in cmds]


def test_the_accelerations_reach_the_law_as_m_hat_times_x_ddot_d(ctrl):
    """Same odometry and reference, with and without guidance/accel: the command differs by
    exactly m_hat u_d' (surge), m_hat z_d'' (heave) and m_hat r_d' (yaw), in FRD."""
    m = ctrl.ctrl.cfg.model
    ff = (0.05, 0.1, 0.2)           # r_dot_d, z_ddot_d, u_dot_d
    other = FsmcControllerNode(context=ctrl.context, parameter_overrides=[Parameter("mode", value="smc_tanh")])
    other.sent = []
    other._send = lambda pub, data: other.sent.append((pub.topic_name, data))
    try:
        for k in range(1, 4):
            ns = k * NS // 10
            odom, r, a = _msgs(ns, _ref(ns), ff)
            ctrl._on_accel(a)
            ctrl._on_ref(r)
            ctrl._on_odom(odom)
            other._on_ref(r)
            other._on_odom(odom)
            (with_ff,), (without,) = _cmd(ctrl), _cmd(other)
            assert with_ff[0] - without[0] == pytest.approx(m["surge"].m * ff[2], rel=1e-9)
            assert with_ff[2] - without[2] == pytest.approx(m["heave"].m * ff[1], rel=1e-9)
            assert with_ff[5] - without[5] == pytest.approx(m["yaw"].m * ff[0], rel=1e-9)
    finally:
        other.destroy_node()


def test_once_accelerations_are_sent_the_controller_waits_for_them_in_any_order(ctrl):
    ff = (0.0, 0.1, 0.0)
    odom, r, a = _msgs(NS // 10, _ref(NS // 10), ff)
    ctrl._on_accel(a)
    ctrl._on_ref(r)
    ctrl._on_odom(odom)
    (first,) = _cmd(ctrl)
    ns = 2 * NS // 10
    odom, r, a = _msgs(ns, _ref(ns), ff)
    ctrl._on_ref(r)
    ctrl._on_odom(odom)
    assert _cmd(ctrl) == []                      # the reference is there, its accelerations not yet
    ctrl._on_accel(a)
    (second,) = _cmd(ctrl)                       # they come last: the command follows at once
    assert second[2] == pytest.approx(first[2], abs=1.0) and ctrl.stats["missing_accel"] == 0


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), 1e6])
def test_a_broken_acceleration_costs_that_steps_feed_forward_only(ctrl, bad):
    for k in (1, 2):
        ns = k * NS // 10
        odom, r, a = _msgs(ns, _ref(ns), (0.0, 0.1 if k == 1 else bad, 0.0))
        ctrl._on_accel(a)
        ctrl._on_ref(r)
        ctrl._on_odom(odom)
    broken = _cmd(ctrl)[-1]
    assert ctrl.stats["rejected_accel"] == 1 and all(map(math.isfinite, broken))
    assert ctrl.mode_state == "tracking"
    ns = 3 * NS // 10
    odom, r, _ = _msgs(ns, _ref(ns), None)
    ctrl._on_ref(r)
    ctrl._on_odom(odom)
    assert _cmd(ctrl) == []                       # the next stamp waits for its accelerations again


class _Status:
    def __init__(self, cap):
        self.cap = cap

    def last(self):
        (m,) = self.cap.of("guidance/status")[-1:]
        return dict(zip(STATUS_FIELDS, m.position))


def test_the_guidance_reports_a_missed_waypoint_and_an_outlier(ros):
    from auv_fsmc.nodes.health import WARN
    cap = Capture(ros)
    try:
        g = cap.g
        g.g.__init__([(0, 0, 0), (10, 0, 0), (20, 0, 0)], 3.0, 0.5)   # a short route for the test
        for k, (x, y) in enumerate([(5.0, 3.0), (10.2, 3.0), (11.0, 3.0)], 1):
            cap.step(k * NS, nav=_nav(k * NS, x=x, y=y, z=0.0))
        st = _Status(cap).last()
        assert st["missed"] == 1 and st["reached"] == 0 and st["target_waypoint"] == 3
        assert st["miss_distance"] == pytest.approx(math.hypot(0.2, 3.0))
        assert g.stats["missed"] == 1 and g.health.level == WARN
        ns = 4 * NS
        cap.step(ns, nav=_nav(ns, x=500.0, y=3.0, z=0.0))         # 489 m in 1 s
        st = _Status(cap).last()
        assert st["odom_outliers"] == 1 and st["target_waypoint"] == 3 and st["complete"] == 0.0
        assert g.stats["odom_outliers"] == 1
    finally:
        cap.close()
