"""Line-of-sight waypoint guidance (section III, eq. 4-7), NED.

For the active leg p_k -> p_{k+1}:
  alpha_k = atan2(y_{k+1} - y_k, x_{k+1} - x_k)                     (eq. 4)
  along-track s and cross-track e of the vehicle in the path frame rotated by alpha_k
  chi_d = alpha_k + atan(-e / Delta)                                  (eq. 5)
  psi_d = chi_d - beta,  beta = asin(v / U), beta = 0 when U < U_min  (eq. 6)
  next leg when |p_{k+1} - p| <= R (eq. 7, sphere of acceptance), or when the vehicle has
  passed the end of the leg (s >= leg length), so a vehicle that misses the sphere
  never circles forever.
Depth is interpolated along the leg by along-track progress. The desired yaw rate is
the analytic derivative of eq. 5 along the motion, chi_d' = -Delta e' / (Delta^2 + e^2)
(the slowly varying sideslip rate beta' is neglected). Speed is the cruise speed until the
last waypoint is accepted, then zero, and the mission is complete.
Integral LOS (optional, sigma > 0) for steady currents: e is replaced by e + sigma e_int,
e_int' = Delta e / ((e + sigma e_int)^2 + Delta^2) (Borhaug et al. 2008).
"""
import math
from typing import NamedTuple

from .angles import wrap_pi
from .errors import ConfigError

_EPS = 1e-9


class Reference(NamedTuple):
    """Desired state at time t (NED): heading psi_d [rad] and its rates, depth z_d [m, down]
    and its rates, surge speed u_d [m/s] and its rate, the LOS aim point, and the status."""
    t: float
    psi_d: float
    r_d: float
    z_d: float
    z_dot_d: float
    u_d: float
    x_aim: float = 0.0
    y_aim: float = 0.0
    r_dot_d: float = 0.0
    z_ddot_d: float = 0.0
    u_dot_d: float = 0.0
    target: int = 1              # index of the waypoint being approached
    cross_track: float = 0.0     # e [m]
    along_track: float = 0.0     # distance still to go on the leg [m]
    complete: bool = False


def validate_waypoints(flat, acceptance_radius=None, name="waypoints"):
    """A flat [x1, y1, z1, x2, ...] list (NED, m) -> list of (x, y, z), or ConfigError."""
    vals = list(flat)
    if len(vals) % 3 != 0:
        raise ConfigError(f"{name} has {len(vals)} numbers: must be a multiple of 3 (x, y, z per waypoint)")
    if len(vals) < 6:
        raise ConfigError(f"{name} has {len(vals) // 3} waypoint(s): at least 2 are needed")
    if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in vals):
        raise ConfigError(f"{name} = {vals} is not allowed: every coordinate must be a finite number")
    wps = [tuple(float(v) for v in vals[i:i + 3]) for i in range(0, len(vals), 3)]
    for i in range(len(wps) - 1):
        L = math.dist(wps[i], wps[i + 1])
        if L < 1e-6:
            raise ConfigError(f"{name}: leg {i + 1} from waypoint {i + 1} to {i + 2} has zero length")
        if acceptance_radius is not None and acceptance_radius >= L:
            raise ConfigError(f"acceptance_radius = {acceptance_radius} is not allowed: must be smaller "
                              f"than every leg, and leg {i + 1} is {L:.3f} m long")
    return wps


class LOSGuidance:
    def __init__(self, waypoints, lookahead=4.0, acceptance_radius=1.0, cruise_speed=1.0,
                 ilos_sigma=0.0, min_speed=0.2):
        self.wps = validate_waypoints([c for w in waypoints for c in w], acceptance_radius)
        self.delta, self.R, self.U = float(lookahead), float(acceptance_radius), float(cruise_speed)
        self.sigma, self.min_speed = float(ilos_sigma), float(min_speed)
        self.reset()

    def reset(self):
        self.k = 0                 # active leg: wps[k] -> wps[k+1]
        self.complete = False
        self.e_int = 0.0
        self._t_prev = None
        self.arrivals = []         # (t, waypoint index) when a waypoint is reached
        self._alpha = self._leg_angle(0, None)

    def _leg_angle(self, k, fallback):
        (x0, y0, _), (x1, y1, _) = self.wps[k], self.wps[k + 1]
        if math.hypot(x1 - x0, y1 - y0) < _EPS:  # vertical leg: keep the previous heading
            return fallback if fallback is not None else 0.0
        return math.atan2(y1 - y0, x1 - x0)      # eq. 4

    def _leg_frame(self, nav):
        (x0, y0, _), (x1, y1, _) = self.wps[self.k], self.wps[self.k + 1]
        a = self._alpha
        ca, sa = math.cos(a), math.sin(a)
        dx, dy = nav.x - x0, nav.y - y0
        s = dx * ca + dy * sa
        e = -dx * sa + dy * ca
        return s, e, math.hypot(x1 - x0, y1 - y0)

    def _advance(self, nav):
        """Eq. 7 plus the passed-the-end rule; may skip several legs in one call."""
        while not self.complete:
            target = self.wps[self.k + 1]
            s, _, L = self._leg_frame(nav)
            inside = math.dist(target, (nav.x, nav.y, nav.z)) <= self.R
            passed = L > _EPS and s >= L
            if not (inside or passed):
                return
            self.arrivals.append((nav.t, self.k + 1))
            if self.k + 2 >= len(self.wps):
                self.complete = True
                return
            self.k += 1
            self.e_int = 0.0
            self._alpha = self._leg_angle(self.k, self._alpha)

    def update(self, nav):
        """Reference for the odometry `nav` (a NavState)."""
        self._advance(nav)
        dt = 0.0 if self._t_prev is None else max(nav.t - self._t_prev, 0.0)
        self._t_prev = nav.t
        if self.complete:
            x, y, z = self.wps[-1]
            return Reference(nav.t, wrap_pi(self._alpha), 0.0, z, 0.0, 0.0, x, y,
                             target=len(self.wps) - 1, complete=True)
        (x0, y0, z0), (_, _, z1) = self.wps[self.k], self.wps[self.k + 1]
        a = self._alpha
        ca, sa = math.cos(a), math.sin(a)
        s, e, L = self._leg_frame(nav)
        # NED velocity over ground (eq. 1, horizontal part)
        cp, sp = math.cos(nav.psi), math.sin(nav.psi)
        xd, yd = nav.u * cp - nav.v * sp, nav.u * sp + nav.v * cp
        e_dot = -xd * sa + yd * ca
        s_dot = xd * ca + yd * sa
        if self.sigma > 0.0:  # ILOS
            e_eff = e + self.sigma * self.e_int
            self.e_int += dt * self.delta * e / (e_eff * e_eff + self.delta * self.delta)
            e_eff = e + self.sigma * self.e_int
        else:
            e_eff = e
        chi_d = a + math.atan(-e_eff / self.delta)                               # eq. 5
        chi_d_dot = -self.delta * e_dot / (self.delta * self.delta + e_eff * e_eff)
        U = math.hypot(nav.u, nav.v)
        beta = math.asin(max(-1.0, min(1.0, nav.v / U))) if U >= self.min_speed else 0.0  # eq. 6
        psi_d = wrap_pi(chi_d - beta)
        if L > _EPS:
            f = min(max(s / L, 0.0), 1.0)
            z_d = z0 + f * (z1 - z0)
            z_dot_d = (z1 - z0) / L * s_dot if 0.0 < f < 1.0 else 0.0
        else:
            z_d, z_dot_d = z1, 0.0
        s_aim = s + self.delta
        return Reference(nav.t, psi_d, chi_d_dot, z_d, z_dot_d, self.U,
                         x0 + s_aim * ca, y0 + s_aim * sa, target=self.k + 1,
                         cross_track=e, along_track=max(L - s, 0.0), complete=False)
