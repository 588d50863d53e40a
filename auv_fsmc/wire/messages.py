"""Translation between ROS messages (REP-103: ENU world, FLU body) and core types (NED/FRD).

All frame algebra is in auv_fsmc.core.frames; this module only moves numbers in and out
of message fields, validates what comes in, and converts time stamps. Every function that
reads or writes a pose, a twist or a wrench takes `conv`, the wire convention
(core.frames.ENU_FLU, REP-103, by default; core.frames.NED_FRD for NED/FRD stacks).
"""
import math

from builtin_interfaces.msg import Time

from ..core import frames as F
from ..core.guidance import Reference
from ..core.nav import NavState
from ..core.runlog import STATE_FIELDS
from . import cdr

NS = 1_000_000_000


def ns_to_stamp(ns, stamp=None):
    stamp = stamp if stamp is not None else Time()
    stamp.sec, stamp.nanosec = divmod(int(ns), NS)
    return stamp


def stamp_to_ns(stamp):
    return stamp.sec * NS + stamp.nanosec


class BadMessage(ValueError):
    """An incoming message that must not be used; the text says why."""


def _finite(*vals):
    return all(math.isfinite(v) for v in vals)


# Physically possible magnitudes: a finite 1.7e308 is as unusable as inf (u - u_d, s = inf - inf
# in the law), so anything beyond these is rejected like a NaN. Positions allow UTM-sized
# coordinates; no AUV moves at 100 m/s or turns at 100 rad/s.
MAX_POSITION = 1e8      # m
MAX_SPEED = 100.0       # m/s
MAX_RATE = 100.0        # rad/s


def _plausible(what, pos, lin, ang):
    if not _finite(*pos, *lin, *ang):
        raise BadMessage(f"{what} has a NaN or infinite field")
    if max(map(abs, pos)) > MAX_POSITION:
        raise BadMessage(f"{what} position {tuple(pos)} is beyond {MAX_POSITION:g} m")
    if max(map(abs, lin)) > MAX_SPEED:
        raise BadMessage(f"{what} linear velocity {tuple(lin)} is beyond {MAX_SPEED:g} m/s")
    if max(map(abs, ang)) > MAX_RATE:
        raise BadMessage(f"{what} angular velocity {tuple(ang)} is beyond {MAX_RATE:g} rad/s")


# -- odometry ---------------------------------------------------------------------------------

def _fill_odometry_fields(msg, stamp_ns, frame, child, values):
    ns_to_stamp(stamp_ns, msg.header.stamp)
    msg.header.frame_id, msg.child_frame_id = frame, child
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    (p.x, p.y, p.z), (o.x, o.y, o.z, o.w), (lin.x, lin.y, lin.z), (ang.x, ang.y, ang.z) = values
    return msg


def fill_odometry(msg, nav, stamp_ns, world_frame, body_frame, conv=F.ENU_FLU):
    """NavState (NED/FRD) -> nav_msgs/Odometry (pose ENU in world_frame, twist FLU in body_frame)."""
    return _fill_odometry_fields(msg, stamp_ns, world_frame, body_frame, _odom_values(nav, conv))


def nav_from_odometry_fields(stamp_ns, frame, child, pos, quat, lin, ang, world_frame, body_frame, quat_tol=1e-3,
                             conv=F.ENU_FLU):
    if world_frame is not None and frame != world_frame:
        raise BadMessage(f"odometry frame_id {frame!r}, expected {world_frame!r}")
    if body_frame is not None and child != body_frame:
        raise BadMessage(f"odometry child_frame_id {child!r}, expected {body_frame!r}")
    if not _finite(*quat):
        raise BadMessage("odometry has a NaN or infinite field")
    _plausible("odometry", pos, lin, ang)
    qx, qy, qz, qw = quat
    qn = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if abs(qn - 1.0) > quat_tol:
        raise BadMessage(f"odometry quaternion norm {qn:.6f} is not 1")
    x, y, z = conv.world(*pos)
    phi, theta, psi = conv.euler(qx / qn, qy / qn, qz / qn, qw / qn)
    u, v, w = conv.body(*lin)
    pp, q, r = conv.body(*ang)
    return NavState(stamp_ns * 1e-9, x, y, z, phi, theta, psi, u, v, w, pp, q, r)


def _odom_fields(msg):
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    return (stamp_to_ns(msg.header.stamp), msg.header.frame_id, msg.child_frame_id, (p.x, p.y, p.z),
            (o.x, o.y, o.z, o.w), (lin.x, lin.y, lin.z), (ang.x, ang.y, ang.z))


def odometry_to_nav(msg, world_frame=None, body_frame=None, quat_tol=1e-3, conv=F.ENU_FLU):
    """nav_msgs/Odometry -> NavState; raises BadMessage for NaN/inf, a non-unit quaternion or wrong frames."""
    return nav_from_odometry_fields(*_odom_fields(msg), world_frame, body_frame, quat_tol, conv)


def odometry_bytes_to_nav(data, world_frame=None, body_frame=None, conv=F.ENU_FLU):
    """Serialized nav_msgs/Odometry -> (stamp ns, NavState); BadMessage as odometry_to_nav."""
    try:
        fields = cdr.unpack_odometry(data)
    except cdr.CdrError as exc:
        raise BadMessage(str(exc)) from None
    return fields[0], nav_from_odometry_fields(*fields, world_frame, body_frame, conv=conv)


def _odom_values(nav, conv=F.ENU_FLU):
    return (conv.world(nav.x, nav.y, nav.z), conv.quat(nav.phi, nav.theta, nav.psi),
            conv.body(nav.u, nav.v, nav.w), conv.body(nav.p, nav.q, nav.r))


def odometry_bytes(nav, stamp_ns, world_frame, body_frame, conv=F.ENU_FLU):
    """NavState -> serialized nav_msgs/Odometry (the same fields as fill_odometry)."""
    return cdr.pack_odometry(stamp_ns, world_frame, body_frame, *_odom_values(nav, conv))


# -- reference --------------------------------------------------------------------------------

def fill_reference(msg, ref, stamp_ns, world_frame, body_frame, conv=F.ENU_FLU):
    """Reference -> nav_msgs/Odometry: the desired state (see the README's topic table).

    orientation = desired heading (level), position x/y = LOS aim point and z = -desired depth
    (ENU), twist in the desired level body frame (FLU): linear.x = u_d, linear.z = desired climb
    rate -z_d', angular.z = desired FLU yaw rate -psi_d'. In NED/FRD: z = depth, linear.z = z_d',
    angular.z = psi_d'."""
    return _fill_odometry_fields(msg, stamp_ns, world_frame, body_frame, _ref_values(ref, conv))


def _ref_values(ref, conv=F.ENU_FLU):
    d = conv.down
    return (conv.world(ref.x_aim, ref.y_aim, ref.z_d), conv.quat(0.0, 0.0, ref.psi_d),
            (ref.u_d, 0.0, d * ref.z_dot_d), (0.0, 0.0, d * ref.r_d))


def reference_bytes(ref, stamp_ns, world_frame, body_frame, conv=F.ENU_FLU):
    """Reference -> serialized nav_msgs/Odometry (the same fields as fill_reference)."""
    return cdr.pack_odometry(stamp_ns, world_frame, body_frame, *_ref_values(ref, conv))


def _ref_from_fields(stamp_ns, pos, quat, lin, ang, conv=F.ENU_FLU):
    if not _finite(*quat):
        raise BadMessage("reference has a NaN or infinite field")
    _plausible("reference", pos, (lin[0], lin[2]), (ang[2],))
    qx, qy, qz, qw = quat
    qn = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if abs(qn - 1.0) > 1e-3:
        raise BadMessage(f"reference quaternion norm {qn:.6f} is not 1")
    _, _, psi_d = conv.euler(qx / qn, qy / qn, qz / qn, qw / qn)
    x_aim, y_aim, z_d = conv.world(*pos)
    d = conv.down
    return Reference(stamp_ns * 1e-9, psi_d, d * ang[2], z_d, d * lin[2], lin[0], x_aim, y_aim)


def reference_from_msg(msg, conv=F.ENU_FLU):
    """nav_msgs/Odometry reference -> core Reference (accelerations zero); raises BadMessage."""
    ns, _, _, pos, quat, lin, ang = _odom_fields(msg)
    return _ref_from_fields(ns, pos, quat, lin, ang, conv)


def reference_bytes_to_ref(data, conv=F.ENU_FLU):
    """Serialized reference -> (stamp ns, Reference); raises BadMessage."""
    try:
        ns, _, _, pos, quat, lin, ang = cdr.unpack_odometry(data)
    except cdr.CdrError as exc:
        raise BadMessage(str(exc)) from None
    return ns, _ref_from_fields(ns, pos, quat, lin, ang, conv)


# -- the reference's accelerations (the feed-forward of eq. 13) --------------------------------
# geometry_msgs/AccelStamped on guidance/accel, stamped as the guidance/reference it belongs to,
# in the same desired level body frame (FLU): linear.x = u_d', linear.z = -z_d'' (up), angular.z
# = -r_d' (FLU yaw acceleration). The other fields are zero.
MAX_ACCEL = 100.0       # m/s^2 and rad/s^2: beyond, no vehicle can follow


def _accel_values(ref, conv=F.ENU_FLU):
    d = conv.down
    return (ref.u_dot_d, 0.0, d * ref.z_ddot_d), (0.0, 0.0, d * ref.r_dot_d)


def fill_accel(msg, ref, stamp_ns, body_frame, conv=F.ENU_FLU):
    """Reference -> geometry_msgs/AccelStamped (see above)."""
    ns_to_stamp(stamp_ns, msg.header.stamp)
    msg.header.frame_id = body_frame
    (msg.accel.linear.x, msg.accel.linear.y, msg.accel.linear.z), (
        msg.accel.angular.x, msg.accel.angular.y, msg.accel.angular.z) = _accel_values(ref, conv)
    return msg


def accel_bytes(ref, stamp_ns, body_frame, conv=F.ENU_FLU):
    """Reference -> serialized geometry_msgs/AccelStamped (same fields as fill_accel)."""
    return cdr.pack_accel(stamp_ns, body_frame, *_accel_values(ref, conv))


def _ff_from_fields(lin, ang, conv=F.ENU_FLU):
    if not _finite(*lin, *ang):
        raise BadMessage("reference acceleration has a NaN or infinite field")
    if max(map(abs, (lin[0], lin[2], ang[2]))) > MAX_ACCEL:
        raise BadMessage(f"reference acceleration {tuple(lin)}, {tuple(ang)} is beyond {MAX_ACCEL:g}")
    d = conv.down
    return d * ang[2], d * lin[2], lin[0]          # r_dot_d, z_ddot_d, u_dot_d (NED/FRD)


def accel_from_msg(msg, conv=F.ENU_FLU):
    """geometry_msgs/AccelStamped -> (r_dot_d, z_ddot_d, u_dot_d); raises BadMessage."""
    a = msg.accel
    return _ff_from_fields((a.linear.x, a.linear.y, a.linear.z), (a.angular.x, a.angular.y, a.angular.z), conv)


def feedforward_used(msg):
    """What fsmc_controller flies with for this AccelStamped: its accelerations, or zero
    feed-forward when they are unusable (so a log records the step the controller took)."""
    try:
        return accel_from_msg(msg)
    except BadMessage:
        return (0.0, 0.0, 0.0)


def accel_bytes_to_ff(data, conv=F.ENU_FLU):
    """Serialized AccelStamped -> (stamp ns, (r_dot_d, z_ddot_d, u_dot_d)); BadMessage with the
    stamp (exc.stamp_ns) when only the values are unusable."""
    try:
        ns, _, lin, ang = cdr.unpack_accel(data)
    except cdr.CdrError as exc:
        raise BadMessage(str(exc)) from None
    try:
        return ns, _ff_from_fields(lin, ang, conv)
    except BadMessage as exc:
        exc.stamp_ns = ns
        raise


def with_feedforward(ref, ff):
    """The reference with the accelerations (r_dot_d, z_ddot_d, u_dot_d)."""
    return ref._replace(r_dot_d=ff[0], z_ddot_d=ff[1], u_dot_d=ff[2])


# -- wrench -----------------------------------------------------------------------------------

def fill_wrench(msg, tau, stamp_ns, body_frame, conv=F.ENU_FLU):
    """Generalized FRD force (X, Y, Z, K, M, N) -> geometry_msgs/WrenchStamped in FLU (or FRD)."""
    ns_to_stamp(stamp_ns, msg.header.stamp)
    msg.header.frame_id = body_frame
    f, m = msg.wrench.force, msg.wrench.torque
    f.x, f.y, f.z = conv.body(tau[0], tau[1], tau[2])
    m.x, m.y, m.z = conv.body(tau[3], tau[4], tau[5])
    return msg


def wrench_to_tau(msg, conv=F.ENU_FLU):
    """geometry_msgs/WrenchStamped (FLU, or FRD) -> FRD tuple; raises BadMessage on NaN/inf."""
    f, m = msg.wrench.force, msg.wrench.torque
    return _tau_from_fields((f.x, f.y, f.z), (m.x, m.y, m.z), conv)


def _tau_from_fields(force, torque, conv=F.ENU_FLU):
    if not _finite(*force, *torque):
        raise BadMessage("wrench has a NaN or infinite field")
    return conv.body(*force) + conv.body(*torque)


def wrench_bytes(tau, stamp_ns, body_frame, conv=F.ENU_FLU):
    """FRD generalized force -> serialized geometry_msgs/WrenchStamped (FLU, or FRD)."""
    return cdr.pack_wrench(stamp_ns, body_frame, conv.body(tau[0], tau[1], tau[2]), conv.body(tau[3], tau[4], tau[5]))


def wrench_bytes_to_tau(data, conv=F.ENU_FLU):
    """Serialized WrenchStamped -> (stamp ns, frame_id, FRD tau); raises BadMessage."""
    try:
        ns, frame, force, torque = cdr.unpack_wrench(data)
    except cdr.CdrError as exc:
        raise BadMessage(str(exc)) from None
    return ns, frame, _tau_from_fields(force, torque, conv)


# -- named scalars (sensor_msgs/JointState used as a stamped, plottable record) ---------------



def controller_state_names(dofs):
    return [f"{d}.{f}" for d in dofs for f in STATE_FIELDS]


def controller_state_values(out, dofs):
    vals = []
    for d in dofs:
        s = out.dofs[d]
        B = list(s.B) + [0.0] * (5 - len(s.B))
        vals += [s.error, s.s, s.d_hat, *B[:5], 1.0 if s.saturated else 0.0, s.tau]
    return vals


def status_values(ref, route=(0, 0, 0)):
    """guidance/status in STATUS_FIELDS order; route: (id, stamp ns, waypoints) of the route in force."""
    return [float(ref.target + 1), ref.cross_track, ref.along_track, 1.0 if ref.complete else 0.0,
            float(ref.reached), float(ref.missed), ref.miss_distance, float(ref.outliers),
            1.0 if ref.circling else 0.0, ref.arrival_distance, float(route[0]), route[1] * 1e-9, float(route[2])]
