"""The navigation state that the plant reports and guidance and control consume."""
import math
from typing import NamedTuple


class NavState(NamedTuple):
    """Vehicle state in the core's frames.

    Position x, y, z [m] in NED; Euler angles phi, theta, psi [rad] (ZYX, NED/FRD);
    body velocities u, v, w [m/s] and p, q, r [rad/s] in FRD; t [s].
    (A NamedTuple: cheap to create in the per-step hot path.)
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
        if self.phi == 0.0 and self.theta == 0.0:
            return self.w
        cf, sf, ct, st = math.cos(self.phi), math.sin(self.phi), math.cos(self.theta), math.sin(self.theta)
        return -st * self.u + ct * sf * self.v + ct * cf * self.w

    @property
    def psi_dot(self):
        """Yaw rate [rad/s] from eq. 1 (third row of T(Theta) omega)."""
        if self.phi == 0.0 and self.theta == 0.0:
            return self.r
        cf, sf, ct = math.cos(self.phi), math.sin(self.phi), math.cos(self.theta)
        return (sf * self.q + cf * self.r) / ct

    def as_tuple(self):
        return tuple(self)
