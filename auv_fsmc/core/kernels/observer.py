"""The current observer's step (core/current_observer.py gives the model and its error dynamics) on named
state: the one source, which CurrentObserver.update and the controller's step (kernels/controller.py) call.

One vehicle only: its branches are on values (the first sample, the thrust lag, the bound on the current),
so its numpy binding is never called (a batch has no observer, core/control.py refuses one).
"""
from typing import NamedTuple

from .prims import cos, maximum, minimum, sin, sqrt


class ObserverParams(NamedTuple):
    """The observer's model (the controller's estimates): m_u, m_v [kg], c_u, c_v [kg] (Coriolis), d_u, d_v
    [kg/m] (quadratic drag); gain L_c [1/s]; k_v [1/s] and l_v [1/m] (the linear sway damping k_v + l_v |u_r|);
    v_max [m/s] (the largest current believed); x_min, x_max [N] (the surge force the thrusters give) and
    lag [s] (their time constant)."""
    m_u: float
    m_v: float
    c_u: float
    c_v: float
    d_u: float
    d_v: float
    gain: float
    k_v: float
    l_v: float
    v_max: float
    x_min: float
    x_max: float
    lag: float


class ObserverState(NamedTuple):
    """started (an odometry sample has been used), the relative velocity u_r, v_r [m/s, FRD], the current
    V_N, V_E [m/s, NED] and the surge force X [N] the model applies (after the thrusters' lag)."""
    started: bool
    u_r: float
    v_r: float
    V_N: float
    V_E: float
    X: float


def observer_step(op, os_, u, v, r, psi, X, Y, dt):
    """One step of dt [s] with the ground velocity (u, v) [m/s] and yaw rate r [rad/s] of the odometry, the
    heading psi [rad] and the surge and sway force (X, Y) [N] commanded over the step. Returns (state, u_r, v_r)."""
    c, s = cos(psi), sin(psi)
    VN, VE = os_.V_N, os_.V_E
    if not os_.started:                 # start at the ground velocity less the current believed so far
        u_r = u - (c * VN + s * VE)
        v_r = v - (-s * VN + c * VE)
        return ObserverState(True, u_r, v_r, VN, VE, os_.X), u_r, v_r
    ur, vr = os_.u_r, os_.v_r
    X = minimum(maximum(X, op.x_min), op.x_max)          # what the thrusters can give, after their lag
    if op.lag > dt:
        X = os_.X + dt / op.lag * (X - os_.X)
    du = (X + op.c_u * vr * r - op.d_u * abs(ur) * ur) / op.m_u
    dv = ((Y - op.c_v * ur * r - op.d_v * abs(vr) * vr) / op.m_v - (op.k_v + op.l_v * abs(ur)) * vr)
    uc, vc = c * VN + s * VE, -s * VN + c * VE          # R_z(psi)^T V_c
    eu, ev = u - ur - uc, v - vr - vc                    # the innovation, in the body
    VN += dt * op.gain * (c * eu - s * ev)               # R_z(psi) e
    VE += dt * op.gain * (s * eu + c * ev)
    norm = sqrt(VN * VN + VE * VE)     # not hypot: numba's may round differently (docs/kernels.md)
    if norm > op.v_max:
        VN, VE = VN * op.v_max / norm, VE * op.v_max / norm
    u_r, v_r = ur + dt * du, vr + dt * dv
    return ObserverState(True, u_r, v_r, VN, VE, X), u_r, v_r


NO_OBSERVER = ObserverParams(1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)   # never stepped
