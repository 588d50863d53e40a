"""The one place where the core's NED/FRD convention meets REP-103's ENU/FLU.

Inside the core (Fossen): world NED (x north, y east, z down), body FRD
(x forward, y starboard, z down), Euler angles roll phi, pitch theta, yaw psi
(ZYX, psi measured from north towards east).
On the ROS wire (REP-103): world ENU (x east, y north, z up), body FLU
(x forward, y port, z up), orientation as a unit quaternion (x, y, z, w).

Both axis swaps are their own inverse: ENU = P·NED with P = [[0,1,0],[1,0,0],[0,0,-1]],
FLU = Q·FRD with Q = diag(1,-1,-1). The ENU←FLU rotation is P·R_nb(phi,theta,psi)·Q,
whose ZYX Euler angles are (yaw, pitch, roll) = (pi/2 - psi, -theta, phi).
The closed forms here are checked against scipy's rotation algebra in the tests.

Wire conventions (`frame_convention` of the nodes): `enu_flu`, REP-103 (the default), or
`ned_frd` for stacks that keep Fossen's frames on the wire (auv_controllers' `odom_ned` /
`base_link_fsd`, many marine drivers): poses NED, orientation the FRD body in NED, twists and
wrenches FRD. `CONVENTIONS[name]` holds the conversions of one; the messages module uses
nothing else.
"""
import math
from typing import Callable, NamedTuple

import numpy as np

from .angles import wrap_pi

P_ENU_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
Q_FLU_FRD = np.diag([1.0, -1.0, -1.0])


def ned_to_enu(x, y, z):
    """World position or velocity NED -> ENU (also ENU -> NED: the swap is an involution)."""
    return y, x, -z


enu_to_ned = ned_to_enu


def frd_to_flu(x, y, z):
    """Body vector FRD -> FLU (also FLU -> FRD)."""
    return x, -y, -z


flu_to_frd = frd_to_flu


def _quat_from_zyx(yaw, pitch, roll):
    cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    return (
        sr * cp * cy - cr * sp * sy,  # x
        cr * sp * cy + sr * cp * sy,  # y
        cr * cp * sy - sr * sp * cy,  # z
        cr * cp * cy + sr * sp * sy,  # w
    )


def _zyx_from_quat(qx, qy, qz, qw):
    """ZYX Euler angles (yaw, pitch, roll) of a unit quaternion."""
    yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    sp = max(-1.0, min(1.0, 2.0 * (qw * qy - qz * qx)))
    pitch = math.asin(sp)
    roll = math.atan2(2.0 * (qw * qx + qy * qz), 1.0 - 2.0 * (qx * qx + qy * qy))
    return yaw, pitch, roll


def quat_enu_flu_from_euler_ned(phi, theta, psi):
    """Orientation of FLU in ENU, quaternion (x, y, z, w), from NED/FRD Euler angles [rad]."""
    return _quat_from_zyx(math.pi / 2.0 - psi, -theta, phi)


def euler_ned_from_quat_enu_flu(qx, qy, qz, qw):
    """NED/FRD Euler angles (phi, theta, psi) [rad], psi in [-pi, pi), from an ENU/FLU quaternion."""
    yaw, pitch, roll = _zyx_from_quat(qx, qy, qz, qw)
    return roll, -pitch, wrap_pi(math.pi / 2.0 - yaw)


def heading_ned_from_yaw_enu(yaw_enu):
    """Compass heading psi (NED, from north, clockwise) from ENU yaw (from east, counter-clockwise)."""
    return wrap_pi(math.pi / 2.0 - yaw_enu)



def _same(x, y, z):
    return x, y, z


def quat_ned_frd_from_euler_ned(phi, theta, psi):
    """Orientation of FRD in NED, quaternion (x, y, z, w), from its ZYX Euler angles [rad]."""
    return _quat_from_zyx(psi, theta, phi)


def euler_ned_from_quat_ned_frd(qx, qy, qz, qw):
    """ZYX Euler angles (phi, theta, psi) [rad], psi in [-pi, pi), of an FRD-in-NED quaternion."""
    yaw, pitch, roll = _zyx_from_quat(qx, qy, qz, qw)
    return roll, pitch, wrap_pi(yaw)


class Convention(NamedTuple):
    """How the core's NED/FRD quantities appear on the wire in one convention."""
    name: str
    world: Callable      # NED world vector -> wire world vector (and back: an involution)
    body: Callable       # FRD body vector -> wire body vector (and back)
    quat: Callable       # (phi, theta, psi) -> wire orientation quaternion (x, y, z, w)
    euler: Callable      # wire quaternion -> (phi, theta, psi)
    down: float          # the wire's z component of a unit vector down (world and body z)


ENU_FLU = Convention("enu_flu", ned_to_enu, frd_to_flu, quat_enu_flu_from_euler_ned, euler_ned_from_quat_enu_flu,
                     -1.0)
NED_FRD = Convention("ned_frd", _same, _same, quat_ned_frd_from_euler_ned, euler_ned_from_quat_ned_frd, 1.0)
CONVENTIONS = {c.name: c for c in (ENU_FLU, NED_FRD)}
