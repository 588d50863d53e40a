"""Well-formed hostile messages through the real nodes: far-future stamps, absurd commands and
velocities, a second odometry source; the failsafes that a deleted line would lose."""
import contextlib
import math
import struct
import time

import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from geometry_msgs.msg import AccelStamped, WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from auv_fsmc.core.guidance import Reference  # noqa: E402
from auv_fsmc.core.nav import NavState  # noqa: E402
from auv_fsmc.wire import qos  # noqa: E402
from auv_fsmc.nodes.fsmc_controller import FsmcControllerNode  # noqa: E402
from auv_fsmc.nodes.health import ERROR  # noqa: E402
from auv_fsmc.nodes.los_guidance import LosGuidanceNode  # noqa: E402
from auv_fsmc.wire.messages import (fill_odometry, fill_reference, fill_wrench, odometry_to_nav,  # noqa: E402
                                     wrench_to_tau)
from auv_fsmc.nodes.plant_sim import PlantSim  # noqa: E402
from auv_fsmc.nodes.runtime import make_executor  # noqa: E402

pytestmark = pytest.mark.ros
NS = 1_000_000_000
ZERO = (0.0,) * 6


class Capture:
    """The controller and guidance, their published messages decoded as any subscriber would."""

    def __init__(self, ros, **params):
        over = [Parameter(k, value=v) for k, v in params.items()]
        self.c = FsmcControllerNode(context=ros.context, parameter_overrides=over)
        self.g = LosGuidanceNode(context=ros.context)
        self.sent = []
        types = {"cmd_wrench": WrenchStamped, "guidance/reference": Odometry, "guidance/accel": AccelStamped}
        for n in (self.c, self.g):
            n._send = lambda pub, data: self.sent.append((pub.topic_name, deserialize_message(data, next(
                (t for k, t in types.items() if pub.topic_name.endswith(k)), JointState))))

    def step(self, ns, nav=None, raw=None):
        """One odom (and, for the controller, the reference the guidance answered with)."""
        self.sent.clear()
        data = raw if raw is not None else serialize_message(fill_odometry(Odometry(), nav or _nav(ns), ns, "world",
                                                                           "base_link"))
        self.g._on_odom(data)
        for t, m in list(self.sent):
            if t.endswith("guidance/accel"):
                self.c._on_accel(serialize_message(m))
            if t.endswith("guidance/reference"):
                self.c._on_ref(serialize_message(m))
        self.c._on_odom(data)
        return self.of("cmd_wrench"), self.of("guidance/reference")

    def of(self, topic):
        return [m for t, m in self.sent if t.endswith(topic)]

    def close(self):
        self.c.destroy_node()
        self.g.destroy_node()


def _nav(ns, **kw):
    return NavState(ns / NS, *[0.0] * 12)._replace(**{"z": 0.5, "u": 0.5, **kw})


@pytest.fixture
def cap(ros):
    c = Capture(ros)
    yield c
    c.close()


def _fly(cap, k0, k1):
    for k in range(k0, k1):
        cmds, refs = cap.step(k * NS // 10)
        assert len(cmds) == 1 and len(refs) == 1, k
        assert wrench_to_tau(cmds[0]) != ZERO and cap.c.mode_state == "tracking"


def test_one_far_future_stamp_locks_nobody_out(cap):
    _fly(cap, 1, 5)
    cmds, refs = cap.step((2**31 - 1) * NS)            # valid otherwise
    assert refs == [] and cmds == [] and cap.c.stats["rejected_odom"] == 1 and cap.g.stats["rejected_odom"] == 1
    _fly(cap, 5, 10)                                    # the real stream goes on being answered


def test_a_far_future_stamp_with_nan_content_moves_no_time_base(cap):
    _fly(cap, 1, 5)
    cmds, _ = cap.step((2**31 - 1) * NS, nav=_nav((2**31 - 1) * NS, u=float("nan")))
    assert cmds == []          # a stamp no plant of this stream waits for is not answered
    cmds, _ = cap.step(5 * NS // 10, nav=_nav(5 * NS // 10, u=float("nan")))
    assert [wrench_to_tau(c) for c in cmds] == [ZERO]   # answered safely so lock-step goes on; stamp not used
    assert cap.c.gate.last == 4 * NS // 10 and cap.g.gate.last == 4 * NS // 10
    _fly(cap, 6, 10)


def test_a_non_normalised_nanosec_is_rejected(cap):
    _fly(cap, 1, 5)
    data = bytearray(serialize_message(fill_odometry(Odometry(), _nav(5 * NS // 10), 5 * NS // 10, "world",
                                                     "base_link")))
    struct.pack_into("<I", data, 8, 0xFFFFFFFF)         # header.stamp.nanosec, after the 4-byte encapsulation
    cmds, refs = cap.step(0, raw=bytes(data))
    assert refs == [] and cap.c.stats["rejected_odom"] == 1 and cap.g.stats["rejected_odom"] == 1
    _fly(cap, 5, 8)


def test_a_restarted_source_is_adopted_after_ten_consistent_stamps_over_a_second(cap):
    """A plant restarted at t = 0 sends at 10 Hz (the spacing is the input here, not a wait): its
    stream is adopted once ten of its stamps have come over a second of receive time; a burst of
    them is not (core: test_hostile_core)."""
    _fly(cap, 1000, 1005)
    rejected, k = 0, 0
    while cap.c.stats["stamp_resyncs"] == 0 and k < 30:
        k += 1
        cmds, refs = cap.step(k * NS // 10)
        rejected += refs == []
        time.sleep(0.11)
    assert 9 <= rejected <= 10 and cap.c.stats["stamp_resyncs"] == cap.g.stats["stamp_resyncs"] == 1
    _fly(cap, k + 1, k + 6)
    assert cap.c.stats["stamp_resyncs"] == 1 and cap.g.stats["stamp_resyncs"] == 1


@pytest.mark.parametrize("kw", [dict(u=1.7e308), dict(u=1.7e308, v=-1.7e308), dict(r=1e300), dict(x=1e300)])
def test_absurd_but_finite_odometry_is_rejected_and_nothing_non_finite_leaves(cap, kw):
    _fly(cap, 1, 5)
    B = {d: list(B) for d, B in cap.c.ctrl.weights.items()}
    cmds, refs = cap.step(5 * NS // 10, nav=_nav(5 * NS // 10, **kw))
    assert refs == [] and [wrench_to_tau(c) for c in cmds] == [ZERO] and cap.of("controller/state") == []
    assert {d: list(B) for d, B in cap.c.ctrl.weights.items()} == B
    _fly(cap, 6, 10)
    assert all(math.isfinite(v) for m in cap.of("controller/state") for v in m.position)


def test_a_law_that_overflows_answers_zero_and_learns_nothing(ros):
    """A finite, plausible pair that the law cannot take (lam so large that s overflows): zero
    wrench, the weights unchanged, diagnostics say so; the next usable pair is tracked."""
    cap = Capture(ros, **{"yaw.lam": 1e308})
    try:
        cap.step(NS // 10)
        B = {d: list(B) for d, B in cap.c.ctrl.weights.items()}
        cmds, _ = cap.step(2 * NS // 10, nav=_nav(2 * NS // 10, psi=3.0))
        assert [wrench_to_tau(c) for c in cmds] == [ZERO] and cap.c.stats["non_finite_law"] >= 1
        assert {d: list(B) for d, B in cap.c.ctrl.weights.items()} == B
        assert all(math.isfinite(b) for B in cap.c.ctrl.weights.values() for b in B)
    finally:
        cap.close()


# -- the plant: any finite command, a second source of odometry ---------------------------

def _spin(ex, pred, timeout):
    end = time.monotonic() + timeout
    while time.monotonic() < end and not pred():
        ex.spin_once(timeout_sec=0.01)
    return pred()


def test_absurd_commands_never_make_the_plant_publish_nan_or_die(ros):
    plant = PlantSim(context=ros.context, parameter_overrides=[Parameter("command_timeout", value=5.0)])
    node = rclpy.create_node("hostile", context=ros.context)
    got = []
    node.create_subscription(Odometry, "odom", got.append, qos.DATA)
    pub = node.create_publisher(WrenchStamped, "cmd_wrench", qos.DATA)
    ex = make_executor(context=ros.context)
    for n in (plant, node):
        ex.add_node(n)
    try:
        for k, f in enumerate([3e4, -1e308, 1e308, 5e4, -3e4, 1e308]):
            assert _spin(ex, lambda: got and got[-1].header.stamp.sec * NS + got[-1].header.stamp.nanosec
                         == plant.t_ns and plant._waiting, 10), k
            pub.publish(fill_wrench(WrenchStamped(), (f, -f, f, f, -f, f), plant.t_ns, "base_link"))
            assert _spin(ex, lambda: plant.stats["steps"] == k + 1, 10), k
        assert _spin(ex, lambda: len(got) >= 7, 5)
    finally:
        ex.shutdown()
        plant.destroy_node()
        node.destroy_node()
    for m in got:
        nav = odometry_to_nav(m)          # raises on NaN/inf or impossible values
        assert all(map(math.isfinite, nav.as_tuple()))
    assert plant.stats["clipped_commands"] == 6 and not plant.finished and plant.health.level != ERROR


def test_a_second_odometry_source_is_reported(ros):
    a = PlantSim(context=ros.context)
    b = PlantSim(context=ros.context, parameter_overrides=[Parameter("t_max", value=1.0)])
    ex = make_executor(context=ros.context)
    for n in (a, b):
        ex.add_node(n)
    try:
        assert _spin(ex, lambda: a.stats.get("odom_publishers", 0) == 2 and a.health.level == ERROR, 10)
    finally:
        ex.shutdown()
        a.destroy_node()
        b.destroy_node()
    assert "2 publishers on /odom" in a.health.message


# -- failsafes a deleted line would lose ----------------------------------------------------

def test_no_odometry_gives_zero_wrench_and_the_no_odom_mode(ros):
    cap = Capture(ros, input_timeout=0.1)
    try:
        _fly(cap, 1, 5)
        cap.sent.clear()
        time.sleep(0.15)
        cap.c._check_stale()
        assert cap.c.mode_state == "no_odom" and cap.c.health.level == ERROR
        assert [wrench_to_tau(c) for c in cap.of("cmd_wrench")] == [ZERO]
        assert cap.of("cmd_wrench")[0].header.stamp.nanosec == 4 * NS // 10     # stamped with the last odom
        _fly(cap, 5, 8)                                  # odometry back: tracking
    finally:
        cap.close()


def test_realtime_guidance_silence_gives_the_safe_action_then_recovers(ros):
    """Odometry keeps coming (so the odometry age alone says all is well) but no reference: after
    input_timeout each odometry is answered with the safe action; references back: tracking."""
    cap = Capture(ros, input_timeout=0.2)
    try:
        _fly(cap, 1, 5)
        for k in range(5, 12):                           # 10 Hz odometry, guidance silent
            cap.sent.clear()
            cap.c._on_odom(serialize_message(fill_odometry(Odometry(), _nav(k * NS // 10), k * NS // 10, "world",
                                                           "base_link")))
            time.sleep(0.05)
            cap.c._check_stale()
        assert cap.c.mode_state == "safe" and cap.c.stats["safe_commands"] >= 2
        assert [wrench_to_tau(c) for c in cap.of("cmd_wrench")] == [ZERO]
        _fly(cap, 12, 16)                                # guidance answers again
    finally:
        cap.close()


def _odom_at(k):
    """Serialized odometry of step k (t = k / 10 s)."""
    return serialize_message(fill_odometry(Odometry(), _nav(k * NS // 10), k * NS // 10, "world", "base_link"))


def _safe_after_three_steps(ros):
    """A Capture that flew steps 1-3 and then, the guidance silent past input_timeout (0.1 s), is in the safe action."""
    cap = Capture(ros, input_timeout=0.1)
    _fly(cap, 1, 3)
    cap.c._on_odom(_odom_at(3))
    time.sleep(0.15)
    cap.c._check_stale()
    assert cap.c.mode_state == "safe"
    return cap


def test_a_guidance_a_step_behind_after_the_safe_action_is_tracked_too(ros):
    """A guidance restarted on a busy machine answers the odometry a step behind the loop (the safe action answers
    each odometry at once, so the plant is already further): a fresh reference for an odometry one step older than
    the latest still brings the controller back, and it then waits for the reference of the next one (in the
    full suite beside load the controller stayed in the safe action for 60 s); an old reference does not."""
    cap = _safe_after_three_steps(ros)
    ser = _odom_at
    try:
        for k in (4, 5):
            cap.c._on_odom(ser(k))                       # answered safely at once
        ref = lambda k: serialize_message(fill_reference(Odometry(), Reference(k / 10, 0.0, 0.0, 1.0, 0.0, 1.0),  # noqa
                                                         k * NS // 10, "world", "base_link"))
        cap.c._on_ref(ref(2))                            # no newer than the last reference before the gap: ignored
        assert cap.c.mode_state == "safe"
        cap.c._on_ref(ref(4))                            # for odometry 4, the loop already at 5: the guidance is back
        assert cap.c.mode_state == "tracking"
        cap.sent.clear()
        cap.c._on_odom(ser(6))
        assert cap.of("cmd_wrench") == []                # waits for the reference of 6 instead of a safe answer
        cap.c._on_ref(ref(6))
        from auv_fsmc.wire.messages import fill_accel
        cap.c._on_accel(serialize_message(fill_accel(AccelStamped(), Reference(0.6, 0.0, 0.0, 1.0, 0.0, 1.0),
                                                     6 * NS // 10, "base_link")))
        assert len(cap.of("cmd_wrench")) == 1 and cap.c.mode_state == "tracking"
    finally:
        cap.close()


def test_guidance_back_after_the_safe_action_is_tracked(ros):
    """The safe action answers each odometry at once, before its reference can arrive; a fresh
    reference still brings the controller back (it used to stay in the safe action for good)."""
    cap = _safe_after_three_steps(ros)
    ser = _odom_at
    try:
        # guidance restarted: the plant's odom reaches the controller first (answered safely at once),
        # then the guidance's reference for that same stamp
        cap.sent.clear()
        cap.c._on_odom(ser(4))
        assert [wrench_to_tau(c) for c in cap.of("cmd_wrench")] == [ZERO]
        ref = fill_reference(Odometry(), Reference(0.4, 0.0, 0.0, 1.0, 0.0, 1.0), 4 * NS // 10, "world", "base_link")
        cap.c._on_ref(serialize_message(ref))
        assert cap.c.mode_state == "tracking"
        cap.g.gate.accept(4 * NS // 10)
        _fly(cap, 5, 8)
    finally:
        cap.close()


@contextlib.contextmanager
def _plant_and_commander(ros, **params):
    """plant_sim and a node that publishes cmd_wrench by hand: (plant, publisher, executor)."""
    plant = PlantSim(context=ros.context, parameter_overrides=[Parameter(k, value=v) for k, v in params.items()])
    node = rclpy.create_node("ctl", context=ros.context)
    pub = node.create_publisher(WrenchStamped, "cmd_wrench", qos.DATA)
    ex = make_executor(context=ros.context)
    for n in (plant, node):
        ex.add_node(n)
    try:
        yield plant, pub, ex
    finally:
        ex.shutdown()
        plant.destroy_node()
        node.destroy_node()


def test_lockstep_plant_steps_with_zero_wrench_after_the_command_timeout(ros):
    with _plant_and_commander(ros, command_timeout=0.2) as (plant, pub, ex):
        assert _spin(ex, lambda: plant._waiting, 5)
        assert _spin(ex, lambda: pub.get_subscription_count() > 0, 5)
        pub.publish(fill_wrench(WrenchStamped(), (200.0, 0.0, 100.0, 0.0, 0.0, 10.0), plant.t_ns, "base_link"))
        assert _spin(ex, lambda: plant.stats["steps"] == 1, 5)
        assert plant.plant._tau == (200.0, 0.0, 100.0, 0.0, 0.0, 10.0)
        assert _spin(ex, lambda: plant.stats["steps"] == 2, 5)       # nothing sent: the timeout steps
        assert plant.stats["timeouts"] == 1 and plant.plant._tau == ZERO   # zero, never the last command


def test_a_lockstep_plant_waits_for_its_first_command_however_long_it_takes(ros):
    """Started before its controller (or discovered late on a busy machine), the plant takes no step and counts no
    command timeout until someone publishes cmd_wrench, nor while that publisher has not answered yet (its
    guidance may still be being discovered); then the first step is taken with that command."""
    plant = PlantSim(context=ros.context, parameter_overrides=[Parameter("command_timeout", value=0.2)])
    ex = make_executor(context=ros.context)
    ex.add_node(plant)
    node = None
    try:
        end = time.monotonic() + 1.0                  # five command timeouts of wall time
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.02)
        assert plant.stats["steps"] == plant.stats["timeouts"] == 0 and plant._waiting
        assert "waiting for a publisher on /cmd_wrench" in plant.health.message
        node = rclpy.create_node("ctl", context=ros.context)
        pub = node.create_publisher(WrenchStamped, "cmd_wrench", qos.DATA)
        ex.add_node(node)
        assert _spin(ex, lambda: plant._waiting and pub.get_subscription_count() > 0, 5)
        end = time.monotonic() + 1.0                  # a publisher that has not answered: still no timeout
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.02)
        assert plant.stats["steps"] == plant.stats["timeouts"] == 0 and plant._waiting
        assert "waiting for the first command on /cmd_wrench" in plant.health.message
        pub.publish(fill_wrench(WrenchStamped(), (10.0, 0.0, 0.0, 0.0, 0.0, 0.0), plant.t_ns, "base_link"))
        assert _spin(ex, lambda: plant.stats["steps"] == 1, 5)
        assert plant.stats["timeouts"] == 0 and plant.plant._tau == (10.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    finally:
        ex.shutdown()
        plant.destroy_node()
        if node is not None:
            node.destroy_node()


def test_realtime_plant_drops_a_stale_command_to_zero(ros):
    with _plant_and_commander(ros, time_mode="realtime", command_timeout=0.15, real_time_factor=1.0) as (
            plant, pub, ex):
        assert _spin(ex, lambda: pub.get_subscription_count() > 0, 5)
        pub.publish(fill_wrench(WrenchStamped(), (200.0, 0.0, 0.0, 0.0, 0.0, 0.0), plant.t_ns, "base_link"))
        assert _spin(ex, lambda: plant.plant._tau[0] == 200.0, 2)
        assert _spin(ex, lambda: plant.plant._tau == ZERO, 2)       # older than command_timeout: zero


def test_a_publish_after_shutdown_is_dropped_not_raised():
    """SIGINT shuts the context down while a callback publishes: the message is dropped quietly;
    before that, a publish error is still an error."""
    from std_msgs.msg import String

    from auv_fsmc.nodes.runtime import publish
    from rosutil import RosContext
    ctx = RosContext()
    node = rclpy.create_node("talker", context=ctx.context)
    pub = node.create_publisher(String, "chatter", 10)
    assert publish(node, pub, String(data="a")) is True
    with pytest.raises(TypeError):
        publish(node, pub, 42)                       # a real error while running
    ctx.shutdown()
    with pytest.raises(Exception):
        pub.publish(String(data="b"))                # what rclpy does after shutdown
    assert publish(node, pub, String(data="b")) is False


@pytest.mark.parametrize("topic", ["thruster_cmd", "fin_cmd"])
def test_a_second_actuator_command_source_is_reported(ros, topic):
    """A second thruster_cmd publisher once lifted the vehicle 7.3 m above the surface while the plant
    said "ok": the plant now counts the publishers of every command topic it steps on."""
    from auv_fsmc.core.paths import config_dir
    plant = PlantSim(context=ros.context, cli_args=["--ros-args", "--params-file",
                                                    str(config_dir() / "remus_survey.yaml")])
    plant.hold = True
    others = [rclpy.create_node(f"src{k}", context=ros.context) for k in range(2)]
    for n in others:
        n.create_publisher(JointState, topic, qos.DATA)
    ex = make_executor(context=ros.context)
    for n in [plant] + others:
        ex.add_node(n)
    try:
        assert _spin(ex, lambda: plant.stats.get(f"{topic}_publishers", 0) == 2 and plant.health.level == ERROR, 10)
    finally:
        ex.shutdown()
        for n in [plant] + others:
            n.destroy_node()
    assert f"2 publishers on /{topic}" in plant.health.message


def test_mission_runner_counts_foreign_actuator_publishers(ros):
    from auv_fsmc.apps.mission_runner import Mission
    from auv_fsmc.core.paths import config_dir
    m = Mission(config_dir() / "remus_survey.yaml", None, context=ros.context)
    intruder = rclpy.create_node("intruder", context=ros.context)
    intruder.create_publisher(JointState, "thruster_cmd", qos.DATA)
    m.executor.add_node(intruder)
    try:
        end = time.monotonic() + 10
        while time.monotonic() < end and "/thruster_cmd" not in m.foreign_publishers():
            m.executor.spin_once(timeout_sec=0.05)
        assert m.foreign_publishers() == {"/thruster_cmd": 2}
    finally:
        m.executor.remove_node(intruder)
        intruder.destroy_node()
        m.destroy()
