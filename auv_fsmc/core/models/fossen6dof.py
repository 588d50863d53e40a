"""The vectorial 6-DOF model of eq. 1-2 (Fossen 2011):

    eta' = J(eta) nu                                               (eq. 1)
    M nu' + C_RB(nu) nu + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta)
          = tau + d + M_A nu_c'                                    (eq. 2)

M = M_RB + M_A; C_RB and C_A are built from M_RB and M_A with Fossen's skew-symmetric
parametrisation (m2c, Thm 3.2), which for a diagonal M_A equals the seed's C_A up to its
printed sign of the (3,4) entry (the seed's matrix is not skew there: a typo).
D(nu_r) = diag(D_lin) + diag(D_quad)|nu_r|. g(eta) is Fossen's eq. 4.6 (the seed prints
cos(theta)cos(phi) where the yaw row has cos(theta)sin(phi): a typo). nu_r = nu - nu_c
with nu_c the water current in body axes; for a current constant in NED,
nu_c' = -S(omega) nu_c (linear part).

State x = (eta, nu): 12 numbers, numpy array.
"""
import math

import numpy as np

from ..angles import wrap_pi
from ..kinematics import euler_rate_matrix, rotation_nb, skew
from ..nav import NavState
from ..vehicle import rigid_body_mass


def m2c(M, nu):
    """C(nu) of a symmetric 6x6 inertia M: skew-symmetric Coriolis-centripetal matrix."""
    a = M[:3, :3] @ nu[:3] + M[:3, 3:] @ nu[3:]
    b = M[3:, :3] @ nu[:3] + M[3:, 3:] @ nu[3:]
    C = np.zeros((6, 6))
    Sa = skew(a)
    C[:3, 3:] = -Sa
    C[3:, :3] = -Sa
    C[3:, 3:] = -skew(b)
    return C


class Fossen6DOFModel:
    n = 12
    name = "fossen6dof"

    def __init__(self, vehicle):
        if vehicle.six is None:
            from ..errors import ConfigError
            raise ConfigError(f"model = 'fossen6dof' needs a vehicle file with a rigid_body section; "
                              f"{vehicle.source} has none")
        self.p = vehicle.six
        self.M_RB = rigid_body_mass(self.p)
        self.M_A = self.p.M_A
        self.M = self.M_RB + self.M_A
        self.M_inv = np.linalg.inv(self.M)

    def restoring(self, eta):
        """g(eta), Fossen 2011 eq. 4.6."""
        p = self.p
        W, B = p.W, p.B
        xg, yg, zg = p.r_g
        xb, yb, zb = p.r_b
        cf, sf = math.cos(eta[3]), math.sin(eta[3])
        ct, st = math.cos(eta[4]), math.sin(eta[4])
        return np.array([
            (W - B) * st,
            -(W - B) * ct * sf,
            -(W - B) * ct * cf,
            -(yg * W - yb * B) * ct * cf + (zg * W - zb * B) * ct * sf,
            (zg * W - zb * B) * st + (xg * W - xb * B) * ct * cf,
            -(xg * W - xb * B) * ct * sf - (yg * W - yb * B) * st,
        ])

    def potential_energy(self, eta):
        """Potential of weight and buoyancy [J] (NED: z down), whose gradient gives g(eta)."""
        p = self.p
        R = rotation_nb(eta[3], eta[4], eta[5])
        return -p.W * (eta[2] + R[2] @ p.r_g) + p.B * (eta[2] + R[2] @ p.r_b)

    def deriv(self, t, x, tau, d, vc_ned=(0.0, 0.0, 0.0)):
        eta, nu = x[:6], x[6:]
        R = rotation_nb(eta[3], eta[4], eta[5])
        eta_dot = np.empty(6)
        eta_dot[:3] = R @ nu[:3]
        eta_dot[3:] = euler_rate_matrix(eta[3], eta[4]) @ nu[3:]
        nu_c = np.zeros(6)
        nu_c[:3] = R.T @ np.asarray(vc_ned, dtype=float)
        nu_r = nu - nu_c
        nu_c_dot = np.zeros(6)
        nu_c_dot[:3] = -np.cross(nu[3:], nu_c[:3])
        damping = (self.p.D_lin + self.p.D_quad * np.abs(nu_r)) * nu_r
        rhs = (np.asarray(tau, dtype=float) + np.asarray(d, dtype=float) + self.M_A @ nu_c_dot
               - m2c(self.M_RB, nu) @ nu - m2c(self.M_A, nu_r) @ nu_r - damping - self.restoring(eta))
        return np.concatenate([eta_dot, self.M_inv @ rhs])

    def initial_state(self, eta, nu):
        return np.concatenate([np.asarray(eta, dtype=float), np.asarray(nu, dtype=float)])

    def nav(self, t, x):
        v = [float(a) for a in x]
        v[5] = wrap_pi(v[5])
        return NavState(t, *v)

    def kinetic_energy(self, x):
        nu = x[6:]
        return 0.5 * nu @ self.M @ nu
