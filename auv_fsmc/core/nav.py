"""The navigation state that the plant reports and guidance and control consume."""
from typing import NamedTuple

from . import kernels

_PY, _NP = kernels.load("python"), kernels.load("numpy")


def _kin(phi):
    return _PY if isinstance(phi, (float, int)) else _NP


def level(phi, theta):
    """Roll and pitch exactly zero floats (the paper model without angle noise): eq. 1 and eq. 3
    simplify, bit for bit."""
    return isinstance(phi, float) and phi == 0.0 and isinstance(theta, float) and theta == 0.0


def _level(nav):
    return level(nav.phi, nav.theta)


class NavState(NamedTuple):
    """Vehicle state in the core's frames.

    Position x, y, z [m] in NED; Euler angles phi, theta, psi [rad] (ZYX, NED/FRD);
    body velocities u, v, w [m/s] and p, q, r [rad/s] in FRD; t [s].
    (A NamedTuple: cheap to create in the per-step hot path.) For a batch of vehicles each field
    but t is an array (N,).
    """
    t: float
    x: float
    y: float
    z: float
    phi: float
    theta: float
    psi: float
    u: float
    v: float
    w: float
    p: float
    q: float
    r: float

    # eq. 1's rates: kernels/kin.py, in the python binding for floats, numpy for a batch
    @property
    def z_dot(self):
        """Depth rate [m/s, down] from eq. 1 (third row of R_b^n nu)."""
        return _kin(self.phi).z_rate(_level(self), self.phi, self.theta, self.u, self.v, self.w)

    @property
    def psi_dot(self):
        """Yaw rate [rad/s] from eq. 1 (third row of T(Theta) omega)."""
        return _kin(self.phi).psi_rate(_level(self), self.phi, self.theta, self.q, self.r)

    @property
    def phi_dot(self):
        """Roll rate [rad/s] from eq. 1 (first row of T(Theta) omega)."""
        return _kin(self.phi).phi_rate(_level(self), self.phi, self.theta, self.p, self.q, self.r)

    @property
    def theta_dot(self):
        """Pitch rate [rad/s] from eq. 1 (second row of T(Theta) omega)."""
        return _kin(self.phi).theta_rate(_level(self), self.phi, self.q, self.r)

    def as_tuple(self):
        return tuple(self)
