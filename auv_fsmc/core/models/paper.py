"""The paper's semi-decoupled surge/sway/heave/yaw model (section II, eq. 8, Table 1).

State x = (x, y, z, psi, u, v, w, r): NED position [m], heading [rad], FRD body
velocities [m/s] and yaw rate [rad/s]. Roll and pitch are zero. Written out (c, d from Table 1):

    m_u u' = tau_X + d_X + c_u v r - d_u u_r|u_r|
    m_v v' = tau_Y + d_Y - c_v u r - d_v v_r|v_r|
    m_w w' = tau_Z + d_Z           - d_w w_r|w_r|
    m_r r' = tau_N + d_N - c_r u v - d_r r|r|
    x' = u cos psi - v sin psi,  y' = u sin psi + v cos psi,  z' = w,  psi' = r   (eq. 1)

Neutral buoyancy: g(eta) = 0. That is the model in still water. In a current (Fossen 2011,
ch. 10) the rigid-body terms act on the velocity over ground nu, the added-mass terms and the
damping on the velocity relative to the water nu_r = nu - nu_c (nu_c = R^T V_c, the current
in body axes), and a current constant in NED turns in body axes as the vehicle turns,
nu_c' = -omega x nu_c = (r v_c, -r u_c, 0):

    M_RB nu' + C_RB(nu) nu + M_A nu_r' + C_A(nu_r) nu_r + D(nu_r) nu_r = tau + d

For such a current this equals the same equation written wholly in nu_r (Fossen's Property
8.1: M_RB nu' + C_RB(nu) nu = M_RB nu_r' + C_RB(nu_r) nu_r), so Table 1's lumped coefficients
need not be split into rigid body and added mass: with c_u = m_v and c_v = m_u (this file's
sway assumptions) the split cancels for any rigid-body mass. Shipped:

    m_u u_r' = tau_X + d_X + c_u v_r r - d_u u_r|u_r|,     u' = u_r' + r v_c
    m_v v_r' = tau_Y + d_Y - c_v u_r r - d_v v_r|v_r|,     v' = v_r' - r u_c
    m_w w'   = tau_Z + d_Z             - d_w w_r|w_r|
    m_r r'   = tau_N + d_N - c_r u_r v_r - d_r r|r|        (the Munk moment: added mass only)

so a vehicle drifting with the current feels no Coriolis force or moment (with the Coriolis
terms on nu it would: c_r u v = 133.5 * 1 * 0.3 = 40 N m in a 0.3 m/s cross current at 1 m/s).
The current's own rate of change in NED (a Gauss-Markov current) is neglected, as in the
6-DOF model.

`deriv` is written on plain components so that the same code steps one vehicle in
floats (fast, no small-array overhead) or many vehicles at once with numpy arrays.
"""
import math
from dataclasses import astuple

from .. import kernels
from ..disturbances import STILL_WATER
from ..nav import NavState
from ..ops import ScalarOps


_PY, _NP = kernels.load("python"), kernels.load("numpy")


def reach(speed, force, d_quad, d_lin=0.0):
    """The larger of |speed| and the terminal speed that a held |force| drives a DOF to against
    its drag (kernels/paper.py's reach); floats or arrays."""
    return (_PY if type(speed) is float else _NP).reach(speed, force, d_quad, d_lin)


class PaperModel:
    n = 8
    name = "paper"

    def __init__(self, vehicle):
        self.p = p = vehicle.semi
        self.coefficients = tuple(float(c) for c in astuple(p))    # kernels/paper.py's p

    def deriv(self, t, x, tau, d, vc_ned=STILL_WATER, xp=math):
        """State derivative. x: 8 components; tau, d: 6 generalized FRD forces (X,Y,Z,K,M,N);
        vc_ned: water current velocity in NED [m/s]. xp = math for floats, numpy for arrays.
        The equation is kernels/paper.py's paper_rates."""
        K = _PY if xp is math or xp is ScalarOps else _NP
        return K.paper_rates(x, tau, d, vc_ned, vc_ned is STILL_WATER, self.coefficients)

    def stiffness(self, x, vc_ned=STILL_WATER, force=(0.0,) * 6):
        """A bound of the largest rate of the velocity dynamics over a step [1/s] (Gershgorin: the
        largest row sum of |d nu'/d nu|): the quadratic drag's 2 d |nu_r| / m (the current adds to
        the relative speed) at the larger of the speed now and the terminal speed sqrt(|force| / d)
        that the held force `force` (|tau| + |d| per DOF) drives it towards, plus the Coriolis
        couplings at the speeds now, e.g. (c_r |u| + c_r |v|) / m_r in yaw. For a batch (arrays),
        one bound per vehicle. The bound is kernels/paper.py's paper_stiffness."""
        K = _PY if type(x[4]) is float else _NP
        return K.paper_stiffness(x, vc_ned, force, self.coefficients)

    def initial_state(self, eta, nu):
        """State from eta = (x, y, z, phi, theta, psi) and nu = (u, v, w, p, q, r); roll/pitch dropped."""
        return (float(eta[0]), float(eta[1]), float(eta[2]), float(eta[5]),
                float(nu[0]), float(nu[1]), float(nu[2]), float(nu[5]))

    def nav(self, t, x):
        return NavState(*(_PY if type(x[3]) is float else _NP).paper_odometry(t, x))

    def kinetic_energy(self, x, vc_ned=STILL_WATER):
        """Kinetic energy [J], relative to the water in a current vc_ned (NED, m/s)."""
        p = self.p
        psi, u, v, w, r = x[3], x[4], x[5], x[6], x[7]
        if vc_ned is not STILL_WATER:
            c, s = math.cos(psi), math.sin(psi)
            u, v, w = u - (vc_ned[0] * c + vc_ned[1] * s), v - (-vc_ned[0] * s + vc_ned[1] * c), w - vc_ned[2]
        return 0.5 * (p.m_u * u * u + p.m_v * v * v + p.m_w * w * w + p.m_r * r * r)
