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

import numpy as np

from .errors import ConfigError
from .ops import ArrayOps, ScalarOps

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


class Leg(NamedTuple):
    """One leg, from waypoint k to k+1 (NED, m). For a batch each field is an array (N,): every
    vehicle's own active leg."""
    x0: float
    y0: float
    z0: float
    x1: float
    y1: float
    z1: float
    alpha: float   # eq. 4; a vertical leg keeps the previous leg's course
    ca: float      # cos alpha
    sa: float      # sin alpha
    L: float       # horizontal length [m]; < _EPS for a vertical leg
    L_inv: float   # 1 / L, 0 for a vertical leg


def leg_table(wps):
    """The legs of a route: a list of Leg."""
    legs, alpha = [], 0.0
    for (x0, y0, z0), (x1, y1, z1) in zip(wps[:-1], wps[1:]):
        L = math.hypot(x1 - x0, y1 - y0)
        if L >= _EPS:
            alpha = math.atan2(y1 - y0, x1 - x0)                           # eq. 4
        legs.append(Leg(x0, y0, z0, x1, y1, z1, alpha, math.cos(alpha), math.sin(alpha), L,
                        1.0 / L if L >= _EPS else 0.0))
    return legs


class LOSGuidance:
    """LOS guidance for one vehicle, or for a batch of `n` vehicles on the same waypoints
    (then the NavState fields are arrays (N,) and so is every field of the Reference, except
    t and u_d)."""

    def __init__(self, waypoints, lookahead=4.0, acceptance_radius=1.0, cruise_speed=1.0,
                 ilos_sigma=0.0, min_speed=0.2, n=None):
        self.wps = validate_waypoints([c for w in waypoints for c in w], acceptance_radius)
        self.delta, self.R, self.U = float(lookahead), float(acceptance_radius), float(cruise_speed)
        self.sigma, self.min_speed = float(ilos_sigma), float(min_speed)
        self.n = n
        self.xp = ScalarOps if n is None else ArrayOps
        legs = leg_table(self.wps)
        if n is None:
            self._leg = legs.__getitem__                  # leg k
        else:
            table = np.array(legs).T                      # (11, legs): one gather per lookup
            self._leg = lambda k: Leg(*table[:, k])       # each vehicle's leg k[j]
        self.reset()

    def reset(self):
        n, nan = self.n, float("nan")
        if n is None:
            self.k, self.complete, self.e_int = 0, False, 0.0     # active leg: wps[k] -> wps[k+1]
            self.arrival_t = [nan] * len(self.wps)                 # s, when each waypoint was reached
        else:
            self.k, self.complete, self.e_int = np.zeros(n, int), np.zeros(n, bool), np.zeros(n)
            self.arrival_t = [np.full(n, nan) for _ in self.wps]
        self._t_prev = None

    def snapshot(self):
        """The route state (one vehicle), for `restore`: an update whose output is rejected undone."""
        return self.k, self.complete, self.e_int, list(self.arrival_t), self._t_prev

    def restore(self, snap):
        self.k, self.complete, self.e_int, arrival_t, self._t_prev = snap
        self.arrival_t = list(arrival_t)

    @property
    def arrivals(self):
        """[(t, waypoint index)] in the order reached (one vehicle)."""
        return [(t, i) for i, t in enumerate(self.arrival_t) if t == t]

    def arrivals_of(self, j):
        """[(t, waypoint index)] of vehicle j of a batch."""
        return [(float(t[j]), i) for i, t in enumerate(self.arrival_t) if t[j] == t[j]]

    def _on_leg(self, nav):
        """The active leg, the vehicle's offset from its start and the along-track distance."""
        leg = self._leg(self.k)
        dx, dy = nav.x - leg.x0, nav.y - leg.y0
        return leg, dx, dy, dx * leg.ca + dy * leg.sa

    def _advance(self, nav):
        """Eq. 7 plus the passed-the-end rule; may skip several legs in one call. Returns
        `_on_leg` for the leg it settles on (so update does not compute it again)."""
        xp, n_wp = self.xp, len(self.wps)
        for _ in range(n_wp):
            k = self.k
            leg, dx, dy, s = on_leg = self._on_leg(nav)
            ex, ey, ez = leg.x1 - nav.x, leg.y1 - nav.y, leg.z1 - nav.z
            inside = xp.sqrt(ex * ex + ey * ey + ez * ez) <= self.R          # eq. 7
            passed = (leg.L >= _EPS) & (s >= leg.L)
            hit = xp.not_(self.complete) & (inside | passed)
            if not xp.any(hit):
                return on_leg
            last = k + 2 >= n_wp
            for i in range(1, n_wp):
                self.arrival_t[i] = xp.where(hit & (k + 1 == i), nav.t, self.arrival_t[i])
            go = hit & xp.not_(last)
            self.complete = self.complete | (hit & last)
            self.k = xp.where(go, k + 1, k)
            self.e_int = xp.where(go, 0.0, self.e_int)
        return self._on_leg(nav)

    def update(self, nav):
        """Reference for the odometry `nav` (a NavState)."""
        xp, delta = self.xp, self.delta
        leg, dx, dy, s = self._advance(nav)     # s: along track
        dt = 0.0 if self._t_prev is None else max(nav.t - self._t_prev, 0.0)
        self._t_prev = nav.t
        k = self.k
        x0, y0, z0, _, _, z1, a, ca, sa, L, L_inv = leg
        e = -dx * sa + dy * ca         # cross track
        # NED velocity over ground (eq. 1, horizontal part)
        cp, sp = xp.cos(nav.psi), xp.sin(nav.psi)
        xd, yd = nav.u * cp - nav.v * sp, nav.u * sp + nav.v * cp
        e_dot = -xd * sa + yd * ca
        s_dot = xd * ca + yd * sa
        if self.sigma > 0.0:  # ILOS
            e_eff = e + self.sigma * self.e_int
            self.e_int = self.e_int + dt * delta * e / (e_eff * e_eff + delta * delta)
            e_eff = e + self.sigma * self.e_int
        else:
            e_eff = e
        chi_d = a + xp.atan(-e_eff / delta)                                          # eq. 5
        chi_d_dot = -delta * e_dot / (delta * delta + e_eff * e_eff)
        U = xp.hypot(nav.u, nav.v)
        beta = xp.where(U >= self.min_speed,                                          # eq. 6
                        xp.asin(xp.clip(nav.v / xp.maximum(U, _EPS), -1.0, 1.0)), 0.0)
        psi_d = xp.wrap_pi(chi_d - beta)
        f = xp.clip(s * L_inv, 0.0, 1.0)                 # depth interpolated by progress
        horizontal = L >= _EPS
        z_d = xp.where(horizontal, z0 + f * (z1 - z0), z1)
        z_dot_d = xp.where(horizontal & (0.0 < f) & (f < 1.0), (z1 - z0) * L_inv * s_dot, 0.0)
        s_aim = s + delta
        ref = Reference(nav.t, psi_d, chi_d_dot, z_d, z_dot_d, self.U, x0 + s_aim * ca, y0 + s_aim * sa,
                        target=k + 1, cross_track=e, along_track=xp.maximum(L - s, 0.0), complete=self.complete)
        c = self.complete
        if xp.any(c):   # finished: hold the last waypoint at zero speed
            w, (xe, ye, ze) = xp.where, self.wps[-1]
            ref = Reference(nav.t, w(c, xp.wrap_pi(a), psi_d), w(c, 0.0, chi_d_dot), w(c, ze, z_d),
                            w(c, 0.0, z_dot_d), w(c, 0.0, self.U), w(c, xe, ref.x_aim), w(c, ye, ref.y_aim),
                            target=w(c, len(self.wps) - 1, k + 1), cross_track=w(c, 0.0, e),
                            along_track=w(c, 0.0, ref.along_track), complete=c)
        return ref
