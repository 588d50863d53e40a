"""Line-of-sight waypoint guidance (section III, eq. 4-7), NED, with a reference model and
honest waypoint bookkeeping.

For the active leg p_k -> p_{k+1}:
  alpha_k = atan2(y_{k+1} - y_k, x_{k+1} - x_k)                     (eq. 4)
  along-track s and cross-track e of the vehicle in the path frame rotated by alpha_k
  chi_d = alpha_k + atan(-e / Delta)                                  (eq. 5)
  psi_d = chi_d - beta,  beta = asin(v / U), beta = 0 when U < U_min  (eq. 6)
Depth is interpolated along the leg by along-track progress. The raw desired yaw rate is the
analytic derivative of eq. 5 along the motion, chi_d' = -Delta e' / (Delta^2 + e^2) (the slowly
varying sideslip rate beta' is neglected). Integral LOS (optional, sigma > 0) for steady
currents: e is replaced by e + sigma e_int, e_int' = Delta e / ((e + sigma e_int)^2 + Delta^2)
(Borhaug et al. 2008).

Where eq. 5 cannot bring the vehicle to the waypoint:
- the waypoint is behind the vehicle along the leg (s >= leg length: a first leg behind the
  start): head for the waypoint itself, chi_d = atan2(y_{k+1} - y, x_{k+1} - x) (pure pursuit);
- waypoint capture (`capture`, on unless switched off): eq. 5 converges to the path over about
  Delta of track, so on a leg shorter than Delta (the paper's first, 2 m) a vehicle that starts
  1 m off passes the waypoint about 0.5 m off, outside a 1 m sphere once its depth lags too. The
  look-ahead is bounded by the leg: D = clip(L - s, R, Delta) in place of Delta, so over the
  leg's last Delta eq. 5 aims at the waypoint itself (continuous where that starts, and ILOS's
  integral still acts), and within R of it along the leg the course is that of a look-ahead R
  (pure pursuit there would spin a vehicle passing over the waypoint off its depth); the rate
  chi_d' = -(D e' - e D') / (D^2 + e^2) with D' = -s' where D = L - s;
- a vertical leg (no horizontal extent): hold the previous leg's course and the position along
  it while the depth changes (core/speed_profile.py); sway is unactuated, so a vehicle that has
  drifted more than R/2 off the waypoint horizontally turns towards it and closes the distance
  at the hold speed, until within R/5 (hysteresis), then holds the course again.

Waypoints (eq. 7): a waypoint is *reached* when the vehicle is inside its sphere of
acceptance, |p_{k+1} - p| <= R. It is *missed* when the vehicle crosses the plane through it
normal to the leg (from the side of the leg's start) without having entered the sphere; the
miss distance is the closest the vehicle came while the leg was active. Either way the next leg
becomes active; after the last waypoint the route is finished (`complete`) and `outcome` says
whether every waypoint was reached. A vehicle already beyond that plane when the leg starts
(behind the start) is not counted as passing: it has to come back.

Odometry that jumps further from the last plausible sample than the vehicle can move
(max_speed dt + margin) is an outlier: it is counted, and the guidance answers as if the vehicle
were still at the last plausible sample (the route never advances on it). Circling: the net
heading change on one leg beyond `circling_angle` (a leg needs at most pi) latches `circling`.

The raw set-points (psi, z, u) go through the reference model (core/refmodel.py) unless it is
None (the paper's raw LOS: psi_d, z_d step at waypoint switches, accelerations zero).
Speed: core/speed_profile.py.
"""
import math
from typing import NamedTuple

import numpy as np

from . import kernels
from .errors import ConfigError
from .kernels.los import GuidanceParams, GuidanceState
from .nav import level
from .ops import ArrayOps, ScalarOps
from .refmodel import filter_parameters
from .speed_profile import SpeedProfile, leg_speed_caps, waypoint_speeds

_EPS = 1e-9
_HOLD = SpeedProfile()    # the vertical-leg position hold without a speed profile (the paper's cruise mode)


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
    complete: bool = False       # the route is finished (every waypoint reached or missed)
    reached: int = 0             # waypoints reached so far
    missed: int = 0              # waypoints missed so far
    miss_distance: float = 0.0   # closest approach to the latest missed waypoint [m] (0: none missed)
    outliers: int = 0            # odometry samples rejected as implausible jumps
    circling: bool = False       # the net heading change on a leg went beyond circling_angle
    arrival_distance: float = 0.0   # distance to the latest reached waypoint as it was reached [m] (0: none)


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
    ux: float      # unit vector of the leg in 3-D: the normal of the plane that passes the waypoint
    uy: float
    uz: float
    L3: float      # 3-D length [m]
    u_wp: float    # speed at the end of the leg (core/speed_profile.py; inf: not slowed)
    u_cap: float   # fastest speed on the leg (core/speed_profile.py; inf: the cruise speed)


def leg_table(wps, profile=None):
    """The legs of a route: a list of Leg."""
    legs, alpha = [], 0.0
    for (x0, y0, z0), (x1, y1, z1) in zip(wps[:-1], wps[1:]):
        L = math.hypot(x1 - x0, y1 - y0)
        if L >= _EPS:
            alpha = math.atan2(y1 - y0, x1 - x0)                           # eq. 4
        L3 = math.dist((x0, y0, z0), (x1, y1, z1))
        legs.append(Leg(x0, y0, z0, x1, y1, z1, alpha, math.cos(alpha), math.sin(alpha), L,
                        1.0 / L if L >= _EPS else 0.0, (x1 - x0) / L3, (y1 - y0) / L3, (z1 - z0) / L3, L3,
                        math.inf, math.inf))
    if profile is not None:
        legs = [leg._replace(u_wp=u, u_cap=c) for leg, u, c in zip(legs, waypoint_speeds(legs, profile),
                                                                   leg_speed_caps(legs, profile))]
    return legs


class LOSGuidance:
    """LOS guidance for one vehicle, or for a batch of `n` vehicles on the same waypoints
    (then the NavState fields are arrays (N,) and so is every field of the Reference but t).

    reference: a refmodel.ReferenceModelConfig, or None for the paper's raw LOS.
    profile: a speed_profile.SpeedProfile, or None for the cruise speed on every leg.
    max_speed, outlier_margin: the odometry outlier bound, max_speed dt + margin [m].
    circling_angle: net heading change on one leg that counts as circling [rad].
    capture: waypoint capture, eq. 5's look-ahead bounded by what is left of the leg (False: the
    paper's eq. 5 to the end of the leg).
    arrival_margin [m]: a waypoint counts as reached within R = acceptance_radius - arrival_margin of
    the odometry (eq. 7's sphere shrunk), so that with navigation in the loop the true vehicle is
    inside sphere_radius = acceptance_radius, the sphere it is judged on, when guidance turns."""

    def __init__(self, waypoints, lookahead=4.0, acceptance_radius=1.0, cruise_speed=1.0,
                 ilos_sigma=0.0, min_speed=0.2, n=None, reference=None, profile=None,
                 max_speed=5.0, outlier_margin=2.0, circling_angle=2.0 * math.pi, capture=True, arrival_margin=0.0):
        self.wps = validate_waypoints([c for w in waypoints for c in w], acceptance_radius)
        if not 0.0 <= arrival_margin < acceptance_radius:
            raise ConfigError(f"arrival_margin = {arrival_margin:g} is not allowed with acceptance_radius = "
                              f"{acceptance_radius:g}: must be >= 0 and smaller")
        self.sphere_radius = float(acceptance_radius)
        self.reference_config, self.profile = reference, profile
        self.n = n
        self.xp = ScalarOps if n is None else ArrayOps
        legs = leg_table(self.wps, profile)
        self._k = kernels.load("python" if n is None else "numpy")      # the equations: kernels/los.py
        legs = legs if n is None else np.array(legs).T     # (17, legs) for a batch: one gather per lookup
        p = profile or _HOLD
        if reference is not None:
            ref_gains, hysteresis, h_max, max_sub = filter_parameters(reference)
        else:
            ref_gains, hysteresis, h_max, max_sub = ((0.0,) * 5,) * 3, 0.0, 1.0, 1
        end = self.wps[-1]
        self.params = GuidanceParams(
            legs, len(self.wps), float(acceptance_radius) - arrival_margin, float(lookahead), bool(capture),
            float(ilos_sigma), float(min_speed), float(cruise_speed),
            (profile is not None, float(p.decel), float(p.min_speed), float(p.hold_gain)), float(end[2]),
            float(end[0]), float(end[1]), float(max_speed), float(outlier_margin), float(circling_angle),
            reference is not None, ref_gains, hysteresis, h_max, max_sub)
        self.reset()

    # the settings a run-time parameter may change (los_guidance's lookahead and cruise_speed), and what the
    # record reads, as attributes over the named parameters and state (kernels/los.py)
    delta = property(lambda self: self.params.delta,
                     lambda self, v: setattr(self, "params", self.params._replace(delta=float(v))))
    U = property(lambda self: self.params.U, lambda self, v: setattr(self, "params", self.params._replace(U=float(v))))
    R = property(lambda self: self.params.R)
    circling_angle = property(lambda self: self.params.circling_angle)
    k = property(lambda self: self.state.k, lambda self, v: setattr(self, "state", self.state._replace(k=v)))
    complete = property(lambda self: self.state.complete)
    outliers = property(lambda self: self.state.outliers)
    circling = property(lambda self: self.state.circling)
    miss_distance = property(lambda self: self.state.miss_distance)
    arrival_distance = property(lambda self: self.state.arrival_distance)
    started = property(lambda self: self.state.started)

    def reset(self):
        """The route from its first leg, nothing recorded, no sample used yet."""
        n, nan, inf = self.n, float("nan"), math.inf
        if n is None:
            self.arrival_t = [nan] * len(self.wps)                 # s, when each waypoint was reached
            self.miss_d = [nan] * len(self.wps)                    # m, closest approach to each missed one
            self.arrival_d = [nan] * len(self.wps)                 # m, distance to each as it was reached
            self.state = GuidanceState(False, 0, False, inf, inf, 0.0, 0.0, 0, False, 0.0, 0.0, False, (0.0,) * 13,
                                       0.0, 0.0, (0.0,) * 10)
        else:
            self.arrival_t = [np.full(n, nan) for _ in self.wps]
            self.miss_d = [np.full(n, nan) for _ in self.wps]
            self.arrival_d = [np.full(n, nan) for _ in self.wps]
            self.state = GuidanceState(False, np.zeros(n, int), np.zeros(n, bool), np.full(n, inf), np.full(n, inf),
                                       np.zeros(n), np.zeros(n), np.zeros(n, int), np.zeros(n, bool), np.zeros(n),
                                       np.zeros(n), np.zeros(n, bool), (0.0,) * 13, 0.0, 0.0, (0.0,) * 10)

    def restart_time(self):
        """The odometry's time base moved (a source with a new clock): the outlier filter, the time
        step and the reference model start over at the next sample; the route state stays."""
        self.state = self.state._replace(started=False)

    def snapshot(self):
        """The route state (one vehicle), for `restore`: an update whose output is rejected undone."""
        return self.state, list(self.arrival_t), list(self.miss_d), list(self.arrival_d)

    def restore(self, snap):
        self.state, arrival_t, miss_d, arrival_d = snap
        self.arrival_t, self.miss_d, self.arrival_d = list(arrival_t), list(miss_d), list(arrival_d)

    # -- the route's record ----------------------------------------------------------------
    @property
    def arrivals(self):
        """[(t, waypoint index)] in the order reached (one vehicle)."""
        return [(t, i) for i, t in enumerate(self.arrival_t) if t == t]

    def arrivals_of(self, j):
        """[(t, waypoint index)] of vehicle j of a batch."""
        return [(float(t[j]), i) for i, t in enumerate(self.arrival_t) if t[j] == t[j]]

    @property
    def misses(self):
        """[(waypoint index, miss distance [m])] (one vehicle)."""
        return [(i, d) for i, d in enumerate(self.miss_d) if d == d]

    def misses_of(self, j):
        return [(i, float(d[j])) for i, d in enumerate(self.miss_d) if d[j] == d[j]]

    @property
    def arrival_distances(self):
        """[(waypoint index, distance [m] as it was reached)] (one vehicle)."""
        return [(i, d) for i, d in enumerate(self.arrival_d) if d == d]

    def arrival_distances_of(self, j):
        return [(i, float(d[j])) for i, d in enumerate(self.arrival_d) if d[j] == d[j]]

    @property
    def outcome(self):
        """'complete' (every waypoint reached), 'complete_with_misses' or 'not_complete' (one vehicle)."""
        return outcome_of(self.complete, len(self.misses))

    # -- one update ------------------------------------------------------------------------
    def update(self, nav):
        """Reference for the odometry `nav` (a NavState): kernels/los.py's guidance_step."""
        K = self._k
        self.state, out = K.guidance_step(self.params, self.state, nav, level(nav.phi, nav.theta), self.arrival_t,
                                          self.miss_d, self.arrival_d)
        psi_d, r_d, r_dot_d, z_d, z_dot_d, z_ddot_d, u_d, u_dot_d, x_aim, y_aim, target, cross, along = out
        st = self.state
        return Reference(nav.t, psi_d, r_d, z_d, z_dot_d, u_d, x_aim, y_aim, r_dot_d, z_ddot_d, u_dot_d,
                         target=target, cross_track=cross, along_track=along, complete=st.complete,
                         reached=K.recorded(self.arrival_t), missed=K.recorded(self.miss_d),
                         miss_distance=st.miss_distance, outliers=st.outliers, circling=st.circling,
                         arrival_distance=st.arrival_distance)


def outcome_of(complete, n_missed):
    """The mission outcome: 'complete' (every waypoint reached), 'complete_with_misses', 'not_complete'."""
    if not complete:
        return "not_complete"
    return "complete" if n_missed == 0 else "complete_with_misses"
