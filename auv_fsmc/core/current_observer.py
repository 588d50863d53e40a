"""The water-relative velocity and the current, from the odometry's ground velocity and the law's own
commands (no DVL water track): an observer on the semi-decoupled surge and sway model.

Body FRD, NED current V_c = (V_N, V_E), constant and horizontal; nu_c = R_z(psi)^T V_c in the body (level
flight: roll and pitch left out, the vehicle flies level within 0.35 rad). The model in the water
(eq. 8's surge and sway rows, the controller's estimates) predicts the relative velocity from the wrench the
law commanded,

    m_u u_r' = X + c_u v_r r - d_u |u_r| u_r
    m_v v_r' = Y - c_v u_r r - d_v |v_r| v_r - m_v (k_v + l_v |u_r|) v_r

(X: the commanded surge force within what the thrusters give, through their lag; k_v, l_v: a linear
sway damping, what lifting surfaces give a real hull (l_v = their lift slopes over
m_v); k_v a floor, so that a model with only quadratic sway drag still brings v_r back to 0 in straight
flight and the split between v_r and the current is defined), and the current takes the innovation,

    V_c' = L_c R_z(psi) (nu_g - nu_r - nu_c)      (nu_g: the odometry's u, v)

With the model's drag exact the error dynamics are, per axis in straight flight, p^2 + (a + L_c) p + a L_c
(a = 2 d_u u / m_u in surge, k_v + l_v u in sway): both roots real and negative, the slower about
min(a, L_c). A drag estimate off by a factor f biases the along-track current by u (1/sqrt(f) - 1) (the
model's speed for the thrust is off by that much): without a water-track the along-track current is only
as good as the drag model; across the hull (v_r -> 0 in straight flight for any drag) it is exact.
"""
import math

from . import kernels
from .kernels.observer import ObserverParams, ObserverState

_STEP = kernels.load("python").observer_step      # kernels/observer.py: the one source of the step


class CurrentObserver:
    """One vehicle's relative velocity (u_r, v_r) [m/s, FRD] and current (V_N, V_E) [m/s, NED] estimates: its
    parameters and state are kernels/observer.py's named tuples (`params`, `state`), stepped by its kernel."""

    def __init__(self, semi, gain=0.1, sway_floor=0.2, sway_lift=0.0, thrust=(-math.inf, math.inf, 0.0), v_max=3.0):
        """semi: the controller's SemiDecoupled estimates (m_u, m_v, c_u, c_v, d_u, d_v); gain: L_c [1/s];
        sway_floor: k_v [1/s]; sway_lift: l_v m_v [kg/m] (the lift slopes along y); thrust: (X_min, X_max [N],
        T [s]): the surge force the thrusters can give and their lag, so the model is driven by the force
        the vehicle gets, not by a command beyond it; v_max: a bound on the current estimate [m/s] (a
        current faster than this is not believed)."""
        m_v = float(semi.m_v)
        self.params = ObserverParams(float(semi.m_u), m_v, float(semi.c_u), float(semi.c_v), float(semi.d_u),
                                     float(semi.d_v), float(gain), float(sway_floor), float(sway_lift) / m_v,
                                     float(v_max), *(float(a) for a in thrust))
        self.reset()

    START = ObserverState(False, 0.0, 0.0, 0.0, 0.0, 0.0)

    def reset(self):
        self.state = self.START

    @property
    def u_r(self):
        """The relative surge velocity [m/s] (None until the first odometry)."""
        return self.state.u_r if self.state.started else None

    @property
    def v_r(self):
        return self.state.v_r if self.state.started else None

    @property
    def current(self):
        """(V_N, V_E) [m/s, NED]."""
        return self.state.V_N, self.state.V_E

    @property
    def X(self):
        """The surge force the model applies [N]."""
        return self.state.X

    def restore(self, state):
        """Back to `state` (a step that did not happen)."""
        self.state = state

    def update(self, u, v, r, psi, X, Y, dt):
        """One step of dt [s] with the ground velocity (u, v) [m/s] and yaw rate r [rad/s] of the odometry,
        the heading psi [rad] and the surge and sway force (X, Y) [N] commanded over the step; returns
        (u_r, v_r)."""
        self.state, u_r, v_r = _STEP(self.params, self.state, u, v, r, psi, X, Y, dt)
        return u_r, v_r
