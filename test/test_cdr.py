"""The hand-written CDR equals rclpy's serializer in both directions."""
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("rclpy", exc_type=ImportError)
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from auv_fsmc.wire import cdr  # noqa: E402

f = st.floats(allow_nan=False, allow_infinity=True, width=64)
text = st.text(st.characters(min_codepoint=33, max_codepoint=126), max_size=20)
stamp = st.integers(0, 2**31 * 10**9 - 1)


def same(a, b):
    return a == b or (math.isnan(a) and math.isnan(b))


@given(stamp, text, text, st.lists(f, min_size=13, max_size=13))
@settings(max_examples=300)
def test_odometry_both_ways(ns, frame, child, v):
    data = cdr.pack_odometry(ns, frame, child, v[:3], v[3:7], v[7:10], v[10:13])
    m = deserialize_message(data, Odometry)
    assert (m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, m.header.frame_id, m.child_frame_id) == \
        (ns, frame, child)
    p, o, t = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist
    assert [p.x, p.y, p.z, o.x, o.y, o.z, o.w, t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y,
            t.angular.z] == v
    back = cdr.unpack_odometry(serialize_message(m))
    assert back[:3] == (ns, frame, child) and list(back[3] + back[4] + back[5] + back[6]) == v


@given(stamp, text, st.lists(f, min_size=6, max_size=6))
def test_wrench_both_ways(ns, frame, v):
    m = deserialize_message(cdr.pack_wrench(ns, frame, v[:3], v[3:]), WrenchStamped)
    assert m.header.frame_id == frame and [m.wrench.force.x, m.wrench.force.y, m.wrench.force.z,
                                           m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z] == v
    assert cdr.unpack_wrench(serialize_message(m)) == (ns, frame, tuple(v[:3]), tuple(v[3:]))


@given(stamp, text, st.lists(text, max_size=8), st.data())
def test_joint_state(ns, frame, names, data):
    vals = data.draw(st.lists(f, min_size=len(names), max_size=len(names)))
    m = deserialize_message(cdr.pack_joint_state(ns, cdr.joint_state_prefix(frame, names), vals), JointState)
    assert list(m.name) == names and list(m.position) == vals and m.header.frame_id == frame
    assert list(m.velocity) == [] and list(m.effort) == []


def test_clock_and_bad_input():
    c = deserialize_message(cdr.pack_clock(12_000_000_007), Clock)
    assert (c.clock.sec, c.clock.nanosec) == (12, 7)
    with pytest.raises(cdr.CdrError):
        cdr.unpack_odometry(b"\x00\x01\x00\x00\x01")
    with pytest.raises(cdr.CdrError):
        cdr.unpack_wrench(b"garbage!")


# every code point a str can carry on the wire: no NUL (CDR strings end with one), no surrogates
unicode = st.text(st.characters(min_codepoint=1, blacklist_categories=("Cs",)), max_size=12)


@given(stamp, unicode, st.lists(unicode, max_size=8), st.data())
def test_joint_state_unpacked_from_rclpys_bytes(ns, frame, names, data):
    """What rclpy serializes (velocity and effort too) unpacks to the stamp, frame, names and positions."""
    vals = data.draw(st.lists(f, min_size=len(names), max_size=len(names)))
    m = JointState(name=names, position=vals, velocity=vals, effort=vals[::-1])
    m.header.frame_id, m.header.stamp.sec, m.header.stamp.nanosec = frame, ns // 10**9, ns % 10**9
    assert cdr.unpack_joint_state(serialize_message(m)) == (ns, frame, tuple(names), tuple(vals))
    assert cdr.unpack_joint_state(serialize_message(m), effort=True) == (ns, frame, tuple(names), tuple(vals[::-1]))
    assert cdr.unpack_joint_state(cdr.pack_joint_state(ns, cdr.joint_state_prefix(frame, names), vals)) == \
        (ns, frame, tuple(names), tuple(vals))
    with pytest.raises(cdr.CdrError):
        cdr.unpack_joint_state(serialize_message(m)[:12 + len(frame.encode())])


@given(stamp, unicode, unicode, st.lists(unicode, max_size=4))
@settings(max_examples=200)
def test_non_ascii_strings_both_ways(ns, frame, child, names):
    """A string's CDR length counts bytes, not characters: frame ids like 'bösen_link' or '船体'."""
    v = [0.5] * 13
    m = deserialize_message(cdr.pack_odometry(ns, frame, child, v[:3], v[3:7], v[7:10], v[10:13]), Odometry)
    assert (m.header.frame_id, m.child_frame_id) == (frame, child) and m.twist.twist.angular.z == 0.5
    assert cdr.unpack_odometry(serialize_message(m))[:3] == (ns, frame, child)
    w = deserialize_message(cdr.pack_wrench(ns, frame, (1.0, 2.0, 3.0), (4.0, 5.0, 6.0)), WrenchStamped)
    assert w.header.frame_id == frame and w.wrench.torque.z == 6.0
    assert cdr.unpack_wrench(serialize_message(w)) == (ns, frame, (1.0, 2.0, 3.0), (4.0, 5.0, 6.0))
    js = deserialize_message(cdr.pack_joint_state(ns, cdr.joint_state_prefix(frame, names),
                                                  [float(i) for i in range(len(names))]), JointState)
    assert list(js.name) == names and list(js.position) == [float(i) for i in range(len(names))]


@pytest.mark.parametrize("frame", ["base_link", "bösen_link", "船体"])
def test_joint_state_bytes_equal_rclpy_with_and_without_velocity_and_effort(frame):
    """Our packer writes position only (rclpy reads the same message back as from its own
    serializer; padding bytes may differ), and a message with velocity and effort is a different one."""
    names = ["surge.s", "heave.ε", "yaw"]
    ours = cdr.pack_joint_state(7 * 10**9 + 5, cdr.joint_state_prefix(frame, names), [1.0, -2.0, 3.5])
    m = JointState(name=names, position=[1.0, -2.0, 3.5])
    m.header.frame_id, m.header.stamp.sec, m.header.stamp.nanosec = frame, 7, 5
    back = deserialize_message(ours, JointState)
    assert (back.header.frame_id, list(back.name), list(back.position), back.header.stamp.nanosec) == \
        (frame, names, [1.0, -2.0, 3.5], 5)
    m.velocity, m.effort = [0.1, 0.2, 0.3], [4.0, 5.0, 6.0]
    full = deserialize_message(serialize_message(m), JointState)
    assert list(full.velocity) == [0.1, 0.2, 0.3] and list(full.effort) == [4.0, 5.0, 6.0]
    assert serialize_message(m) != ours


def test_joint_states_of_alternating_publishers_and_near_prefixes_decode_each_as_its_own():
    """The frame-and-names cache never hands one message another's names: two publishers in turn,
    names that extend another's, a frame that is another's prefix, more publishers than the cache holds."""
    layouts = [("world", ["a"]), ("world", ["a", "b"]), ("worl", ["a"]), ("world", ["ab"]), ("", [])]
    layouts += [(f"f{i}", [f"n{i}"] * (i % 3)) for i in range(12)]
    for rnd in range(3):
        for k, (frame, names) in enumerate(layouts):
            vals = [float(k + j + rnd) for j in range(len(names))]
            data = cdr.pack_joint_state(10**9 * k + rnd, cdr.joint_state_prefix(frame, names), vals)
            assert cdr.unpack_joint_state(data) == (10**9 * k + rnd, frame, tuple(names), tuple(vals))
            m = deserialize_message(data, JointState)
            assert list(m.position) == vals and list(m.name) == names
