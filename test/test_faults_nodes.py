"""Bad data at run time: nothing non-finite leaves a node; rejected input gets a safe answer;
missing references lead to the safe action and recovery."""
import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from auv_fsmc.core.guidance import Reference  # noqa: E402
from auv_fsmc.core.nav import NavState  # noqa: E402
from auv_fsmc.nodes.fsmc_controller import FsmcControllerNode  # noqa: E402
from auv_fsmc.nodes.los_guidance import LosGuidanceNode  # noqa: E402
from auv_fsmc.wire.messages import fill_odometry, fill_reference, wrench_to_tau  # noqa: E402
from rosutil import RosContext  # noqa: E402

pytestmark = pytest.mark.ros
anything = st.floats(allow_nan=True, allow_infinity=True) | st.floats(-1e300, 1e300)


@pytest.fixture(scope="module")
def nodes():
    ctx = RosContext()
    c = FsmcControllerNode(context=ctx.context)
    g = LosGuidanceNode(context=ctx.context)
    sent = []
    types = {"cmd_wrench": WrenchStamped, "guidance/reference": Odometry}

    def capture(pub, data):   # the nodes publish serialized bytes: decode them as any subscriber would
        cls = next((t for k, t in types.items() if pub.topic_name.endswith(k)), JointState)
        sent.append((pub.topic_name, deserialize_message(data, cls) if isinstance(data, bytes) else data))
    for n in (c, g):
        n._send = capture
    yield c, g, sent
    c.destroy_node()
    g.destroy_node()
    ctx.shutdown()


def _odom(ns, vals, quat, frames=("world", "base_link")):
    m = Odometry()
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(ns, 1_000_000_000)
    m.header.frame_id, m.child_frame_id = frames
    p, t = m.pose.pose.position, m.twist.twist
    p.x, p.y, p.z, t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z = vals
    o = m.pose.pose.orientation
    o.x, o.y, o.z, o.w = quat
    return m


counter = iter(range(1, 10**9))


@given(st.lists(anything, min_size=9, max_size=9), st.lists(anything, min_size=4, max_size=4),
       st.sampled_from([("world", "base_link"), ("map", "base_link"), ("world", "")]))
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_no_nan_or_inf_ever_leaves_a_node(nodes, vals, quat, frames):
    c, g, sent = nodes
    sent.clear()
    ns = next(counter) * 100_000_000
    ref = fill_reference(Odometry(), Reference(ns * 1e-9, 0.3, 0.0, 2.0, 0.0, 1.0, 5.0, 1.0), ns, "world",
                         "base_link")
    c._on_ref(serialize_message(ref))
    c._on_odom(serialize_message(_odom(ns, vals, quat, frames)))
    g._on_odom(serialize_message(_odom(ns, vals, quat, frames)))
    cmds = [m for t, m in sent if t.endswith("cmd_wrench")]
    assert len(cmds) == 1                       # every odom is answered, a bad one with zero wrench
    assert all(math.isfinite(v) for v in wrench_to_tau(cmds[0]))
    for t, m in sent:
        if t.endswith("guidance/reference"):
            o = m.pose.pose
            assert all(math.isfinite(v) for v in (o.position.x, o.position.y, o.position.z, o.orientation.z,
                                                  m.twist.twist.linear.x, m.twist.twist.angular.z))
        if t.endswith("controller/state") or t.endswith("guidance/status"):
            assert all(math.isfinite(v) for v in m.position)


def test_bad_odometry_is_counted_and_answered_with_zero(nodes):
    c, g, sent = nodes
    sent.clear()
    before = c.stats["rejected_odom"]
    ns = next(counter) * 100_000_000
    c._on_odom(serialize_message(_odom(ns, [float("nan")] + [0.0] * 8, (0.0, 0.0, 0.0, 1.0))))
    assert c.stats["rejected_odom"] == before + 1
    (topic, cmd), = [(t, m) for t, m in sent if t.endswith("cmd_wrench")]
    assert wrench_to_tau(cmd) == (0.0,) * 6
    # the rejected message's stamp is never used: an earlier valid stamp is still new
    c._on_odom(serialize_message(_odom(ns - 1, [0.0] * 9, (0.0, 0.0, 0.0, 1.0))))
    assert c.stats["rejected_odom"] == before + 1 and c.gate.last == ns - 1
    c._on_odom(serialize_message(_odom(ns - 2, [0.0] * 9, (0.0, 0.0, 0.0, 1.0))))   # stamp going backwards
    assert c.stats["rejected_odom"] == before + 2


@pytest.mark.parametrize("action", ["zero", "hold"])
def test_missing_reference_gives_the_safe_action_then_recovers(action):
    import time

    from rclpy.parameter import Parameter
    ctx = RosContext()
    c = FsmcControllerNode(context=ctx.context, parameter_overrides=[
        Parameter("input_timeout", value=0.2), Parameter("safe_action", value=action)])
    sent = []
    c._send = lambda pub, data: sent.append(
        (pub.topic_name, wrench_to_tau(deserialize_message(data, WrenchStamped)) if pub.topic_name.endswith(
            "cmd_wrench") else None))
    ser = serialize_message
    try:
        nav = NavState(0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        c._on_ref(ser(fill_reference(Odometry(), Reference(0.1, 0.0, 0.0, 1.0, 0.0, 1.0), 100_000_000, "world",
                                     "base_link")))
        c._on_odom(ser(fill_odometry(Odometry(), nav, 100_000_000, "world", "base_link")))
        assert c.mode_state == "tracking"
        # next odom, no reference for it
        nav2 = NavState(0.2, 0.0, 0.0, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        c._on_odom(ser(fill_odometry(Odometry(), nav2, 200_000_000, "world", "base_link")))
        time.sleep(0.25)
        c._check_stale()
        assert c.mode_state == "safe" and c.stats["safe_commands"] == 1
        tau = [t for name, t in sent if name.endswith("cmd_wrench")][-1]
        if action == "zero":
            assert tau == (0.0,) * 6
        else:   # hold the depth and heading of the moment the reference went missing
            assert (c._hold.z_d, c._hold.psi_d, c._hold.u_d) == (1.5, 0.0, 0.0) and math.isfinite(tau[2])
        # the reference comes back: normal control
        c._on_ref(ser(fill_reference(Odometry(), Reference(0.3, 0.0, 0.0, 1.0, 0.0, 1.0), 300_000_000, "world",
                                     "base_link")))
        c._on_odom(ser(fill_odometry(Odometry(), NavState(0.3, *nav2.as_tuple()[1:]), 300_000_000, "world",
                                     "base_link")))
        assert c.mode_state == "tracking" and c._hold is None
    finally:
        c.destroy_node()
        ctx.shutdown()


def test_a_guidance_back_far_behind_the_loop_brings_tracking_back_and_a_stale_one_does_not():
    """In the safe action the controller answers each odometry at once, so in lock-step the loop races ahead of a
    guidance restarted on a busy machine: its first references answer odometry seconds (of sim time) old. A
    reference stamped later than the last one brings tracking back however far behind it is (bounded by
    input_timeout, the guidance never caught up beside two CPU hogs); the next odometry then waits for its own
    reference. A reference repeating the last stamp (a stale set-point) does not."""
    import time

    from rclpy.parameter import Parameter
    ctx = RosContext()
    c = FsmcControllerNode(context=ctx.context, parameter_overrides=[Parameter("input_timeout", value=0.2)])
    sent = []
    c._send = lambda pub, data: sent.append(pub.topic_name)
    ser = serialize_message

    def ref(k):
        return ser(fill_reference(Odometry(), Reference(0.1 * k, 0.0, 0.0, 1.0, 0.0, 1.0), k * 100_000_000,
                                  "world", "base_link"))

    def odom(k):
        nav = NavState(0.1 * k, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        return ser(fill_odometry(Odometry(), nav, k * 100_000_000, "world", "base_link"))

    def commands():
        return sum(1 for t in sent if t.endswith("cmd_wrench"))
    try:
        c._on_ref(ref(1))
        c._on_odom(odom(1))
        assert c.mode_state == "tracking"
        c._on_odom(odom(2))             # no reference for it: the guidance is gone
        time.sleep(0.25)
        c._check_stale()
        assert c.mode_state == "safe"
        for k in range(3, 60):          # the safe action answers each odometry at once: the loop races on
            c._on_odom(odom(k))
        assert c.mode_state == "safe" and commands() == 59
        c._on_ref(ref(1))               # the last stamp again: stale, no way back
        assert c.mode_state == "safe"
        c._on_ref(ref(3))               # a guidance back, 5.6 s of sim time behind the latest odometry
        assert c.mode_state == "tracking"
        c._on_odom(odom(60))            # waits for its own reference
        assert commands() == 59
        c._on_ref(ref(60))
        assert commands() == 60 and c.mode_state == "tracking"
    finally:
        c.destroy_node()
        ctx.shutdown()
