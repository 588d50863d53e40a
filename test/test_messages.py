"""Message translation: round trips through the wire types, and rejection of bad input."""
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("nav_msgs", exc_type=ImportError)
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402

from auv_fsmc.core.guidance import Reference  # noqa: E402
from auv_fsmc.core.nav import NavState  # noqa: E402
from auv_fsmc.wire import messages as M  # noqa: E402
from auv_fsmc.nodes.tf import static_frames  # noqa: E402

f = st.floats(-1e4, 1e4)
ang = st.floats(-math.pi, math.pi - 1e-9)


vel = st.floats(-M.MAX_SPEED, M.MAX_SPEED)
rate = st.floats(-M.MAX_RATE, M.MAX_RATE)


@given(st.integers(0, 10**15), f, f, f, st.floats(-1.5, 1.5), st.floats(-1.5, 1.5), ang, vel, vel, vel, rate, rate,
       rate)
@settings(max_examples=200)
def test_odometry_round_trip(ns, x, y, z, phi, theta, psi, u, v, w, p, q, r):
    nav = NavState(ns * 1e-9, x, y, z, phi, theta, psi, u, v, w, p, q, r)
    back = M.odometry_to_nav(M.fill_odometry(Odometry(), nav, ns, "world", "base_link"), "world", "base_link")
    for a, b in zip(nav.as_tuple()[1:], back.as_tuple()[1:]):
        assert b == pytest.approx(a, abs=1e-9 * (1 + abs(a)))
    assert M.stamp_to_ns(M.ns_to_stamp(ns)) == ns


@pytest.mark.parametrize("field,value", [("x", 1.7e308), ("u", 1.7e308), ("v", -1.7e308), ("u", 100.5),
                                         ("r", 101.0), ("z", 2e8)])
def test_physically_impossible_odometry_is_rejected(field, value):
    """A finite 1.7e308 is as unusable as inf: u - u_d, s = inf - inf downstream."""
    nav = NavState(1.0, *[0.0] * 12)._replace(**{field: value})
    with pytest.raises(M.BadMessage, match="beyond"):
        M.odometry_to_nav(M.fill_odometry(Odometry(), nav, 1, "world", "base_link"), "world", "base_link")


def test_odometry_is_rep103():
    nav = NavState(0.0, 10.0, 5.0, 3.0, 0.0, 0.0, math.pi / 2, 1.0, 0.5, 0.2, 0.0, 0.0, 0.1)
    m = M.fill_odometry(Odometry(), nav, 0, "world", "base_link")
    p = m.pose.pose.position
    assert (p.x, p.y, p.z) == (5.0, 10.0, -3.0)               # ENU: east, north, up
    assert (m.twist.twist.linear.y, m.twist.twist.linear.z, m.twist.twist.angular.z) == (-0.5, -0.2, -0.1)  # FLU


@pytest.mark.parametrize("mutate,why", [
    (lambda m: setattr(m.pose.pose.position, "x", float("nan")), "NaN"),
    (lambda m: setattr(m.twist.twist.angular, "z", float("inf")), "NaN or infinite"),
    (lambda m: setattr(m.pose.pose.orientation, "w", 2.0), "quaternion norm"),
    (lambda m: setattr(m.header, "frame_id", "map"), "frame_id"),
])
def test_bad_odometry_is_rejected(mutate, why):
    m = M.fill_odometry(Odometry(), NavState(0.0, *([0.0] * 12)), 0, "world", "base_link")
    mutate(m)
    with pytest.raises(M.BadMessage, match=why):
        M.odometry_to_nav(m, "world", "base_link")


def test_reference_and_wrench_round_trip():
    ref = Reference(0.0, 0.3, -0.02, 2.5, 0.04, 1.1, 7.0, -3.0)
    back = M.reference_from_msg(M.fill_reference(Odometry(), ref, 0, "world", "base_link"))
    for k in ("psi_d", "r_d", "z_d", "z_dot_d", "u_d", "x_aim", "y_aim"):
        assert getattr(back, k) == pytest.approx(getattr(ref, k), abs=1e-12)
    tau = (10.0, 0.0, -20.0, 0.0, 0.0, 3.0)
    w = M.fill_wrench(WrenchStamped(), tau, 0, "base_link")
    assert (w.wrench.force.z, w.wrench.torque.z) == (20.0, -3.0)
    assert M.wrench_to_tau(w) == tau


def test_static_companion_frames_are_the_axis_swaps():
    import numpy as np
    from scipy.spatial.transform import Rotation

    from auv_fsmc.core.frames import P_ENU_NED, Q_FLU_FRD
    (_, ned, _, q1), (_, frd, _, q2) = static_frames("world", "base_link")
    assert (ned, frd) == ("world_ned", "base_link_frd")
    np.testing.assert_allclose(Rotation.from_quat(q1).as_matrix(), P_ENU_NED, atol=1e-12)
    np.testing.assert_allclose(Rotation.from_quat(q2).as_matrix(), Q_FLU_FRD, atol=1e-12)


def test_reference_wire_convention_pinned_by_hand():
    """REP-103 by hand, independently of the writer: a desired turn to starboard (NED r_d = +0.1
    rad/s, clockwise seen from above) is FLU angular.z = -0.1; heading 90 deg (east) is an ENU yaw
    of 0 (x east): quaternion (0, 0, 0, 1); depth 2 m is ENU z = -2; a desired descent 0.3 m/s
    (z_dot_d = +0.3, down) is linear.z = -0.3. Flipping a sign in writer and reader together
    still fails here."""
    ref = Reference(1.0, math.pi / 2, 0.1, 2.0, 0.3, 1.5, x_aim=10.0, y_aim=4.0)
    m = M.fill_reference(Odometry(), ref, 1_000_000_000, "world", "base_link")
    o, t, p = m.pose.pose.orientation, m.twist.twist, m.pose.pose.position
    assert t.angular.z == pytest.approx(-0.1) and t.linear.z == pytest.approx(-0.3) and t.linear.x == 1.5
    assert (o.x, o.y, o.w) == pytest.approx((0.0, 0.0, 1.0)) and abs(o.z) < 1e-12
    assert (p.x, p.y, p.z) == pytest.approx((4.0, 10.0, -2.0))
    hand = Odometry()                       # written by hand, read by the reader
    hand.pose.pose.orientation.w = 1.0
    hand.pose.pose.position.z = -2.0
    hand.twist.twist.angular.z, hand.twist.twist.linear.z, hand.twist.twist.linear.x = -0.1, -0.3, 1.5
    back = M.reference_from_msg(hand)
    assert (back.r_d, back.z_dot_d, back.z_d, back.u_d) == pytest.approx((0.1, 0.3, 2.0, 1.5))
    assert back.psi_d == pytest.approx(math.pi / 2)
