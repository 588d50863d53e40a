"""A NED/FRD stack (auv_controllers' odom_ned / base_link_frd, many marine drivers): with
`frame_convention: ned_frd` the guidance and controller take its odometry and give cmd_wrench in
FRD, with no relay. The driver here is written by hand (scipy's rotation, no project frame code):
it steps the core plant on the FRD wrench it receives and publishes NED odometry."""
import math
import time

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from auv_fsmc.core import params as P  # noqa: E402
from auv_fsmc.core.scenario import make_plant  # noqa: E402
from auv_fsmc.nodes.fsmc_controller import FsmcControllerNode  # noqa: E402
from auv_fsmc.nodes.los_guidance import LosGuidanceNode  # noqa: E402
from auv_fsmc.nodes.runtime import make_executor  # noqa: E402
from auv_fsmc.wire import qos  # noqa: E402

pytestmark = pytest.mark.ros
ROUTE = [0.0, 0.0, 0.0, 12.0, 0.0, 1.0, 20.0, 4.0, 1.0]
WORLD, BODY = "odom_ned", "base_link_frd"


class NedDriver:
    """A vehicle whose driver speaks NED/FRD: odometry pose NED in odom_ned, twist FRD in
    base_link_frd; it takes cmd_wrench as FRD forces and moments."""

    def __init__(self, node):
        self.plant = make_plant(P.validate(P.PLANT, {}, "plant_sim"))
        self.node = node
        self.pub = node.create_publisher(Odometry, "odom", qos.DATA)
        node.create_subscription(WrenchStamped, "cmd_wrench", self.on_cmd, qos.DATA)
        self.k, self.track, self.frames = 0, [], set()

    def stamp_ns(self):
        return self.k * 100_000_000

    def publish(self):
        s = self.plant.measure()
        m = Odometry()
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(self.stamp_ns(), 10**9)
        m.header.frame_id, m.child_frame_id = WORLD, BODY
        p = m.pose.pose.position
        p.x, p.y, p.z = s.x, s.y, s.z
        o = m.pose.pose.orientation
        o.x, o.y, o.z, o.w = Rotation.from_euler("ZYX", [s.psi, s.theta, s.phi]).as_quat()
        tw = m.twist.twist
        tw.linear.x, tw.linear.y, tw.linear.z = s.u, s.v, s.w
        tw.angular.x, tw.angular.y, tw.angular.z = s.p, s.q, s.r
        self.pub.publish(m)
        self.track.append((s.x, s.y, s.z))

    def on_cmd(self, msg):
        if msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec != self.stamp_ns():
            return
        self.frames.add(msg.header.frame_id)
        f, t = msg.wrench.force, msg.wrench.torque
        self.plant.step((f.x, f.y, f.z, t.x, t.y, t.z))      # FRD as it comes: no sign flips
        self.k += 1
        self.publish()


def test_a_ned_frd_driver_flies_the_route_without_a_relay(ros):
    common = [Parameter("frame_convention", value="ned_frd"), Parameter("world_frame", value=WORLD),
              Parameter("body_frame", value=BODY)]
    g = LosGuidanceNode(context=ros.context, parameter_overrides=common + [Parameter("waypoints", value=ROUTE)])
    c = FsmcControllerNode(context=ros.context, parameter_overrides=common + [Parameter("input_timeout", value=30.0)])
    drv_node = rclpy.create_node("ned_driver", context=ros.context)
    drv = NedDriver(drv_node)
    status = []
    drv_node.create_subscription(JointState, "guidance/status", lambda m: status.append(list(m.position)), qos.DATA)
    ex = make_executor(context=ros.context)
    for n in (g, c, drv_node):
        ex.add_node(n)
    try:
        end = time.monotonic() + 60.0
        while time.monotonic() < end and drv_node.count_subscribers("odom") < 2:
            ex.spin_once(timeout_sec=0.05)
        drv.publish()
        last_k, stall = 0, time.monotonic()
        end = time.monotonic() + 240.0
        while time.monotonic() < end and not (status and status[-1][3] > 0.5) and drv.k < 1200:
            ex.spin_once(timeout_sec=0.05)
            if drv.k != last_k:
                last_k, stall = drv.k, time.monotonic()
            elif time.monotonic() - stall > 1.0:      # a lost message: send the same step again
                drv.publish()
                stall = time.monotonic()
    finally:
        ex.shutdown()
        for n in (g, c, drv_node):
            n.destroy_node()
    assert status and status[-1][3] > 0.5, f"route not finished in {drv.k} steps; last status {status[-1:]}"
    assert status[-1][4] == 2 and status[-1][5] == 0          # both waypoints reached, none missed
    assert drv.frames == {BODY}
    track = np.array(drv.track)
    for wp in np.array(ROUTE).reshape(-1, 3)[1:]:            # the true track enters every sphere (R = 1 m)
        assert np.min(np.linalg.norm(track - wp, axis=1)) <= 1.0, wp
    assert track[:, 2].min() > -0.05                         # never above the surface (NED z down)
    assert math.isfinite(track.sum())


def _ned_odom(ns, z=0.0, psi=0.0, u=0.0):
    m = Odometry()
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(ns, 10**9)
    m.header.frame_id, m.child_frame_id = WORLD, BODY
    m.pose.pose.position.z = z
    o = m.pose.pose.orientation
    o.x, o.y, o.z, o.w = Rotation.from_euler("ZYX", [psi, 0.0, 0.0]).as_quat()
    m.twist.twist.linear.x = u
    return m


@pytest.mark.parametrize("what", ["shallow", "heading", "slow"])
def test_the_controllers_ned_frd_command_pushes_towards_the_reference(ros, what):
    """Written by hand in NED/FRD: too shallow -> +Z (down), heading north wanting east -> +N
    (clockwise seen from above), too slow -> +X. A reference in NED: z = depth, angular.z = psi_d'."""
    from rclpy.serialization import serialize_message
    c = FsmcControllerNode(context=ros.context, parameter_overrides=[
        Parameter("frame_convention", value="ned_frd"), Parameter("world_frame", value=WORLD),
        Parameter("body_frame", value=BODY)])
    sent = []
    c._send = lambda pub, data: sent.append((pub.topic_name, data))
    try:
        ns = 100_000_000
        ref = _ned_odom(ns, z={"shallow": 3.0}.get(what, 0.0), psi={"heading": math.pi / 2}.get(what, 0.0),
                        u={"slow": 1.0}.get(what, 0.0))
        c._on_ref(serialize_message(ref))
        c._on_odom(serialize_message(_ned_odom(ns)))
        from rclpy.serialization import deserialize_message
        cmd = deserialize_message(next(d for t, d in sent if t.endswith("cmd_wrench")), WrenchStamped)
        f, t = cmd.wrench.force, cmd.wrench.torque
        assert cmd.header.frame_id == BODY
        state = deserialize_message(next(d for t, d in sent if t.endswith("controller/state")), JointState)
        error = dict(zip(state.name, state.position))
        if what == "shallow":
            assert f.z > 1.0 and abs(t.z) < 1e-9
            assert error["heave.error"] == pytest.approx(-3.0)        # x~ = z - z_d, NED: 0 - 3
        elif what == "heading":
            assert t.z > 1.0 and abs(f.z) < 1e-9
            assert error["yaw.error"] == pytest.approx(-math.pi / 2)  # psi - psi_d: 0 - pi/2
        else:
            assert f.x > 1.0
    finally:
        c.destroy_node()


def test_the_wire_fields_in_ned_frd_are_the_cores_own():
    """Written out by hand: in NED/FRD a pose, twist, wrench and reference go on the wire as
    the core holds them (the ENU/FLU images are the swaps of core/frames.py)."""
    from auv_fsmc.core import frames as F
    from auv_fsmc.core.guidance import Reference
    from auv_fsmc.wire import cdr
    from auv_fsmc.wire import messages as M
    from helpers import nav
    s = nav(t=1.0, x=1.0, y=2.0, z=3.0, psi=0.4, u=1.5, v=-0.2, w=0.1, r=0.05, phi=0.1, theta=-0.2, p=0.01, q=0.02)
    ns, frame, child, pos, quat, lin, ang = cdr.unpack_odometry(M.odometry_bytes(s, 10**9, WORLD, BODY, F.NED_FRD))
    assert (frame, child, pos, lin, ang) == (WORLD, BODY, (1.0, 2.0, 3.0), (1.5, -0.2, 0.1), (0.01, 0.02, 0.05))
    np.testing.assert_allclose(Rotation.from_quat(quat).as_euler("ZYX"), [0.4, -0.2, 0.1], atol=1e-12)
    back = M.nav_from_odometry_fields(ns, frame, child, pos, quat, lin, ang, WORLD, BODY, conv=F.NED_FRD)
    np.testing.assert_allclose(back, s, atol=1e-12)
    tau = (10.0, -2.0, 30.0, 0.5, -4.0, 6.0)
    _, _, force, torque = cdr.unpack_wrench(M.wrench_bytes(tau, 0, BODY, F.NED_FRD))
    assert force + torque == tau
    assert M.wrench_bytes_to_tau(M.wrench_bytes(tau, 0, BODY, F.NED_FRD), F.NED_FRD)[2] == tau
    ref = Reference(1.0, 0.7, 0.02, 4.0, 0.1, 1.2, 5.0, 6.0)
    _, _, _, pos, quat, lin, ang = cdr.unpack_odometry(M.reference_bytes(ref, 10**9, WORLD, BODY, F.NED_FRD))
    assert pos == (5.0, 6.0, 4.0) and lin == (1.2, 0.0, 0.1) and ang == (0.0, 0.0, 0.02)
    assert Rotation.from_quat(quat).as_euler("ZYX")[0] == pytest.approx(0.7)
    got = M.reference_bytes_to_ref(M.reference_bytes(ref, 10**9, WORLD, BODY, F.NED_FRD), F.NED_FRD)[1]
    np.testing.assert_allclose(got[:8], ref[:8], atol=1e-12)
