"""The navigation state that the plant reports and guidance and control consume."""
from typing import NamedTuple

from .ops import ops_of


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

    @property
    def z_dot(self):
        """Depth rate [m/s, down] from eq. 1 (third row of R_b^n nu)."""
        if _level(self):
            return self.w
        xp = ops_of(self.phi)
        cf, sf, ct, st = xp.cos(self.phi), xp.sin(self.phi), xp.cos(self.theta), xp.sin(self.theta)
        return -st * self.u + ct * sf * self.v + ct * cf * self.w

    @property
    def psi_dot(self):
        """Yaw rate [rad/s] from eq. 1 (third row of T(Theta) omega)."""
        if _level(self):
            return self.r
        xp = ops_of(self.phi)
        cf, sf, ct = xp.cos(self.phi), xp.sin(self.phi), xp.cos(self.theta)
        return (sf * self.q + cf * self.r) / ct

    @property
    def phi_dot(self):
        """Roll rate [rad/s] from eq. 1 (first row of T(Theta) omega)."""
        if _level(self):
            return self.p
        xp = ops_of(self.phi)
        sf, cf, tt = xp.sin(self.phi), xp.cos(self.phi), xp.tan(self.theta)
        return self.p + sf * tt * self.q + cf * tt * self.r

    @property
    def theta_dot(self):
        """Pitch rate [rad/s] from eq. 1 (second row of T(Theta) omega)."""
        if _level(self):
            return self.q
        xp = ops_of(self.phi)
        return xp.cos(self.phi) * self.q - xp.sin(self.phi) * self.r

    def as_tuple(self):
        return tuple(self)
