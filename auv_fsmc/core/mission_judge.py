"""The mission judged on the vehicle's track (its true state when one is recorded): how deep into
each sphere of acceptance it went, how far it stayed from the route's path, and the energy it
spent per kilometre (issue #29; docs/results.md, "Verdicts on the true state").

Fed in blocks of steps, like core/metrics.py's MetricsAccumulator, with the position p [m, NED],
the body velocity nu (6,) [FRD], the commanded body wrench tau (6,) [FRD], and the waypoint the
guidance approached at each step (`target`, an index into the route; waypoint 0 is the route's
start and is not judged).

- **Sphere margin** of waypoint k: R - d_min, d_min the closest the track came to it over its
  window: the steps on which the guidance approached it, and after the guidance passed it the
  following steps for as long as the distance still shrinks (the closest approach on the way by,
  where the measured position that switched the leg was ahead of the true one). Entered: d_min <= R.
  A waypoint the guidance has passed and the track never entered is missed.
- **Path error**: the distance from p to the segment wps[k-1] -> wps[k] of the leg being flown
  (3-D), RMS and max over the counted steps: error against the route itself, not against the
  reference each controller was handed. Kept per leg too: core/metrics.py judges on it the legs
  too short for a steady sample (a dense route's), where the per-DOF steady figures judge nothing.
  (A turn's corner, cut by the guidance on purpose, lies in it: on long legs it is a figure, not a
  verdict; a torpedo AUV turning on 8 m circles between 25 m legs is 3 m off its path in RMS.)
- **Energy**: the integral of sum_i |tau_i nu_i| dt [J], the mechanical power of each commanded
  generalised force (a thruster spends energy braking too; propulsive losses are not modelled),
  the command held over each interval (the last counted step over the interval before it, as
  core/metrics.py holds it); per km of distance travelled over ground (sum |dp|).
"""
import math

import numpy as np


class TrackJudge:
    """Sphere margins, path error and energy of one run (see the module docstring)."""

    def __init__(self, waypoints, radius):
        self.wps = np.asarray(waypoints, dtype=float).reshape(-1, 3)
        self.R = float(radius)
        n = len(self.wps)
        self.d_min = np.full(n, math.inf)
        self.tail = np.full(n, math.nan)        # passed, still closing in: the last distance (nan: no tail open)
        self.passed = np.zeros(n, bool)
        self.path_n, self.path_sum2, self.path_max = 0, 0.0, 0.0
        self.legs = {}                          # target waypoint -> [counted steps, sum of path error^2]
        self.energy, self.distance = 0.0, 0.0
        self._last = None                       # (t, p (3,), power, live) of the open interval
        self._last_dt = 0.0
        self.steps = 0

    def add(self, t, p, nu, tau, target, live, done=None, after=None):
        """A block of m steps: t (m,), p (m, 3), nu (m, 6), tau (m, 6), target (m,), live (m,) bool
        (the step enters the figures: finite, not the terminal sample), done (m,) the step reports
        the route complete (every waypoint passed; its position still counts for the spheres), after
        (m,) the steps the path error counts (default: the live ones)."""
        t = np.asarray(t, dtype=float).reshape(-1)
        m = t.size
        if m == 0:
            return
        self.steps += m
        # per component in rows (3, m), (6, m): numpy reduces along a row several times faster than down a column
        p = np.ascontiguousarray(np.asarray(p, dtype=float).reshape(m, 3).T)
        nu, tau = (np.ascontiguousarray(np.asarray(a, dtype=float).reshape(m, 6).T) for a in (nu, tau))
        target = np.rint(np.asarray(target, dtype=float).reshape(m)).astype(int)
        seen = np.isfinite(p).all(axis=0)
        live = np.asarray(live, dtype=bool).reshape(m) & seen
        n = len(self.wps)
        done = np.zeros(m, bool) if done is None else np.asarray(done, dtype=bool).reshape(m)
        # sphere margins: the window of each waypoint
        beyond = np.where(done, n, target)
        for k in range(1, n):
            d = np.where(seen, _norm(p - self.wps[k][:, None]), math.inf)
            on = seen & (beyond == k)
            if on.any():
                self.d_min[k] = min(self.d_min[k], float(d[on].min()))
            gone = beyond > k
            if not gone.any():
                continue
            first = int(np.argmax(gone))
            if not self.passed[k]:
                self.passed[k] = True
                self.tail[k] = math.inf
            if not math.isnan(self.tail[k]):     # the way by: while the distance still shrinks
                ds = d[first:]
                grow = np.flatnonzero(np.diff(np.concatenate(([self.tail[k]], ds))) >= 0.0)
                end = int(grow[0]) if grow.size else ds.size
                if end:
                    self.d_min[k] = min(self.d_min[k], float(ds[:end].min()))
                self.tail[k] = ds[end - 1] if end == ds.size else math.nan
        # path error: distance to the leg's segment
        k = np.clip(target, 1, n - 1)
        w = self.wps.T
        a, b = w[:, k - 1], w[:, k]
        ab = b - a
        L2 = np.sum(ab * ab, axis=0)
        s = np.clip(np.sum((p - a) * ab, axis=0) / np.where(L2 > 0.0, L2, 1.0), 0.0, 1.0)
        e = _norm(p - (a + s * ab))
        use = live if after is None else live & np.asarray(after, dtype=bool).reshape(m)
        if use.any():
            eu = e[use]
            self.path_n += eu.size
            self.path_sum2 += float(np.dot(eu, eu))
            self.path_max = max(self.path_max, float(eu.max()))
            for leg in np.unique(target[use]):
                el = e[use & (target == leg)]
                acc = self.legs.setdefault(int(leg), [0, 0.0])
                acc[0] += el.size
                acc[1] += float(np.dot(el, el))
        # energy and distance, the command held over each interval that starts at a counted step
        power = np.where(live, np.sum(np.abs(tau * nu), axis=0), 0.0)
        if self._last is not None:
            T = np.concatenate(([self._last[0]], t))
            P = np.concatenate((self._last[1][:, None], p), axis=1)
            W = np.concatenate(([self._last[2]], power))
            ok = np.concatenate(([self._last[3]], live))
        else:
            T, P, W, ok = t, p, power, live
        dt = np.diff(T)
        self.energy += float(np.dot(W[:-1], dt))
        step = _norm(np.diff(P, axis=1))
        self.distance += float(np.sum(np.where(ok[:-1] & ok[1:], step, 0.0)))
        if dt.size:
            self._last_dt = float(dt[-1])
        self._last = (float(t[-1]), p[:, -1].copy(), float(power[-1]), bool(live[-1]))

    def path_error_rms_over(self, legs):
        """The path error RMS over the counted steps of the legs to these waypoints (nan: none)."""
        n = sum(self.legs[k][0] for k in legs if k in self.legs)
        return math.sqrt(sum(self.legs[k][1] for k in legs if k in self.legs) / n) if n else math.nan

    def result(self):
        """{"spheres": [{"waypoint", "closest", "margin", "entered", "passed"}], "sphere_margin_min",
        "misses": [(waypoint, closest)], "path_error_rms", "path_error_max", "energy", "distance",
        "energy_per_km"}; margins and closest approaches nan for a waypoint never approached."""
        spheres = []
        for k in range(1, len(self.wps)):
            d = float(self.d_min[k]) if math.isfinite(self.d_min[k]) else math.nan
            spheres.append({"waypoint": k, "closest": d, "margin": self.R - d, "entered": bool(d <= self.R),
                            "passed": bool(self.passed[k])})
        margins = [s["margin"] for s in spheres if s["passed"] or s["entered"]]
        energy = self.energy       # the last counted step holds for the interval before it (metrics.py's rule)
        if self._last is not None and self._last[3]:
            energy += self._last[2] * self._last_dt
        return {"spheres": spheres,
                "sphere_margin_min": float(min(margins)) if margins else math.nan,
                "misses": [(s["waypoint"], s["closest"]) for s in spheres if s["passed"] and not s["entered"]],
                "path_error_rms": math.sqrt(self.path_sum2 / self.path_n) if self.path_n else math.nan,
                "path_error_max": self.path_max if self.path_n else math.nan,
                "energy": energy, "distance": self.distance,
                "energy_per_km": energy / (self.distance / 1000.0) if self.distance > 0.0 else math.nan}


def _norm(v):
    """The Euclidean norm of each column of v (3, m)."""
    return np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def route_of_params(p):
    """(waypoints (n, 3) NED, acceptance radius R) of los_guidance's parameters (validated, or as stored
    in a bag), or None where they do not give a route."""
    from .params import GUIDANCE
    try:
        wps = np.array(p["waypoints"], dtype=float).reshape(-1, 3)
        R = float(p.get("acceptance_radius", next(s.default for s in GUIDANCE if s.name == "acceptance_radius")))
    except (KeyError, TypeError, ValueError):
        return None
    return (wps, R) if len(wps) >= 2 and np.isfinite(wps).all() and R > 0.0 else None
