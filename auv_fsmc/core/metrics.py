"""Tracking and control-effort metrics of a run (per DOF: surge, heave, yaw).

Inputs are uniformly or non-uniformly sampled series; integrals use the rectangle rule
with the command held over each interval (as the plant applies it).

Which samples count:
- every error is x~ = x - x_d against the reference the controller was handed (its own
  DofState.error), not against the raw set-point of the guidance;
- the terminal sample (the step that reports the route complete, u_d = 0, whose command the
  plant never applies) enters no figure;
- a non-finite error or command is counted (`non_finite_steps`) and enters no sum;
- "after transient": t >= t0 + t_transient; "steady": after the transient and at least
  t_settle after the latest waypoint switch (the guidance's step to a new leg is a change of
  the reference, not a disturbance). Per-leg steady RMS are kept too.

Truth beside measurement: given the true state beside the odometry (a simulator's ground truth),
every figure is computed on the true state, the tracking errors as x~_true = x~ + (x_true - x)
(the same reference, the vehicle's true u, z, psi), and the odometry's figures are kept under
"measured". Given the route, core/mission_judge.py judges the waypoints on that track (sphere
margins), and adds the path error and the energy per km.
"""
import math

import numpy as np

from .angles import wrap_pi
from .guidance import outcome_of
from .mission_judge import TrackJudge

DOF_NAMES = ("surge", "heave", "yaw")
ERROR_UNITS = {"surge": "m/s", "heave": "m", "yaw": "rad"}
T_TRANSIENT, T_SETTLE = 20.0, 15.0     # s: the start-up transient, the window after each waypoint switch


class MetricsAccumulator:
    """The metrics of a run, fed in blocks of steps as they come (bounded memory for a run of
    any length); run_metrics() is this with one block, so there is one implementation.

    Per step: t [s], e (3,) x~ per DOF, tau (3,) the command of each DOF, sat (3,) saturation
    flags, ct the cross-track error [m], target the index of the waypoint being approached,
    done the step reports the route complete. A step's interval is held until the next step's
    t (the rectangle rule with the command held, as the plant applies it); the last step holds
    for the interval before it, unless it is the terminal sample."""

    def __init__(self, t_transient=T_TRANSIENT, t_settle=T_SETTLE, components=("X", "Z", "N"), route=None):
        """components: the names of the wrench components fed as tau (X, Z, N; X, M, N when depth is
        flown through pitch), given in the result as effort_components. route: (waypoints (n, 3)
        NED, acceptance radius R) for the track's judgement (core/mission_judge.py), or None."""
        self.t_transient, self.t_settle = float(t_transient), float(t_settle)
        self.components = tuple(components)
        self.judge = None if route is None else TrackJudge(*route)
        self.measured = None     # the odometry's figures, once the true state is given beside it
        self.n, self.t0 = 0, None
        z = lambda: np.zeros(3)  # noqa: E731
        self.n_use, self.sum_e2, self.max_abs, self.iae = 0, z(), z(), z()
        self.max_tau = z()
        self.n_after, self.sum_e2_after, self.max_after = 0, z(), z()
        self.n_steady, self.sum_e2_steady, self.max_steady = 0, z(), z()
        self.legs = {}           # target waypoint -> [steady samples, sum e^2 (3,)]
        self.effort, self.tv, self.t_sat = z(), z(), z()
        self.effort_after, self.tv_after = z(), z()
        self.t_sat_any, self.t_live = 0.0, 0.0
        self.non_finite = 0
        self.ct_sum2 = 0.0
        self.att = None          # max |roll|, max |pitch| [rad], min depth [m] (negative: above the surface)
        self._last = None        # (t, |e|, tau, sat, live, after) of the latest step, whose interval is still open
        self._last_dt = 0.0
        self._target, self._t_switch = None, -math.inf

    def add(self, t, e, tau, sat, ct, att=None, target=None, done=None, nav=None, truth=None, wrench=None):
        """A block of m steps: t (m,), e (m, 3), tau (m, 3), sat (m, 3), ct (m,); att (m, 3):
        roll, pitch [rad] and depth [m] of the vehicle (optional); target (m,) the waypoint
        approached (default: one leg); done (m,) the step reports the route complete. nav (m, 13):
        the odometry (NAV_FIELDS), truth (m, 13) the true state beside it (given from the first
        block on, or never), wrench (m, 6) the commanded body wrench: the track's judgement needs
        nav (or truth) and wrench."""
        t = np.asarray(t, dtype=float).reshape(-1)
        m = t.size
        if m == 0:
            return
        if truth is not None:
            if self.measured is None:
                if self.n:
                    raise ValueError("the true state must be given from the first block on")
                self.measured = MetricsAccumulator(self.t_transient, self.t_settle, self.components)
            self.measured.add(t, e, tau, sat, ct, att, target, done)
            truth, nav = np.asarray(truth, dtype=float).reshape(m, 13), np.asarray(nav, dtype=float).reshape(m, 13)
            dx = truth[:, [7, 3, 6]] - nav[:, [7, 3, 6]]           # u, z, psi: true minus measured
            dx[:, 2] = wrap_pi(dx[:, 2])                           # the heading's difference wrapped
            e = np.asarray(e, dtype=float).reshape(m, 3) + dx
            if att is not None:
                att = truth[:, [4, 5, 3]]
        elif self.measured is not None:
            raise ValueError("the true state was given with the first block: give it with every block")
        # per DOF in rows (3, m): numpy reduces along a row several times faster than down a column of (m, 3)
        e, tau, sat = (np.ascontiguousarray(np.asarray(a, dtype=float).reshape(m, 3).T) for a in (e, tau, sat))
        ct = np.asarray(ct, dtype=float).reshape(m)
        target = np.zeros(m) if target is None else np.asarray(target, dtype=float).reshape(m)
        done = np.zeros(m, bool) if done is None else np.asarray(done, dtype=bool).reshape(m)
        if self.t0 is None:
            self.t0 = float(t[0])
        self.n += m
        finite = np.isfinite(e).all(axis=0) & np.isfinite(tau).all(axis=0) & np.isfinite(ct)
        self.non_finite += int(np.count_nonzero(~finite))
        live = finite & ~done                     # the samples that enter the figures
        e, tau, ct = np.where(live, e, 0.0), np.where(live, tau, 0.0), np.where(live, ct, 0.0)
        sat = np.where(live, sat, 0.0)
        ae = np.abs(e)
        # the latest waypoint switch at or before each step
        prev = np.concatenate(([target[0] if self._target is None else self._target], target[:-1]))
        t_sw = np.maximum.accumulate(np.concatenate(([self._t_switch], np.where(target != prev, t, -math.inf))))[1:]
        self._target, self._t_switch = float(target[-1]), float(t_sw[-1])
        after = live & (t >= self.t0 + self.t_transient)
        steady = after & (t >= t_sw + self.t_settle)
        track = truth if truth is not None else nav
        if self.judge is not None and track is not None and wrench is not None:
            self.judge.add(t, track[:, 1:4], track[:, 7:13], np.asarray(wrench, dtype=float).reshape(m, 6), target,
                           live, done, after)
        self.n_use += int(np.count_nonzero(live))
        self.sum_e2 += np.sum(e * e, axis=1)
        self.max_abs = np.maximum(self.max_abs, ae.max(axis=1))
        self.max_tau = np.maximum(self.max_tau, np.abs(tau).max(axis=1))
        self.ct_sum2 += float(np.dot(ct, ct))
        if after.any():
            ea = e[:, after]
            self.n_after += ea.shape[1]
            self.sum_e2_after += np.sum(ea * ea, axis=1)
            self.max_after = np.maximum(self.max_after, np.abs(ea).max(axis=1))
        if steady.any():
            es = e[:, steady]
            self.n_steady += es.shape[1]
            self.sum_e2_steady += np.sum(es * es, axis=1)
            self.max_steady = np.maximum(self.max_steady, np.abs(es).max(axis=1))
            for k in np.unique(target[steady]):
                el = e[:, steady & (target == k)]
                leg = self.legs.setdefault(int(k), [0, np.zeros(3)])
                leg[0] += el.shape[1]
                leg[1] += np.sum(el * el, axis=1)
        if att is not None:
            a = np.asarray(att, dtype=float).reshape(m, 3)[finite]
            if a.size:
                now = (float(np.abs(a[:, 0]).max()), float(np.abs(a[:, 1]).max()), float(a[:, 2].min()))
                self.att = now if self.att is None else (max(self.att[0], now[0]), max(self.att[1], now[1]),
                                                         min(self.att[2], now[2]))
        # the intervals that this block closes: the open step's and all but the block's last
        if self._last is not None:
            lt, lae, ltau, lsat, llive, lafter = self._last
            T = np.concatenate(([lt], t))
            AE, TAU, SAT = (np.concatenate((last[:, None], a), axis=1) for last, a in ((lae, ae), (ltau, tau),
                                                                                       (lsat, sat)))
            LIVE, AFTER = np.concatenate(([llive], live)), np.concatenate(([lafter], after))
        else:
            T, AE, TAU, SAT, LIVE, AFTER = t, ae, tau, sat, live, after
        dt = np.diff(T)
        self._close(dt, AE[:, :-1], TAU[:, :-1], SAT[:, :-1], LIVE[:-1], AFTER[:-1])
        # chattering: sum |tau_{k+1} - tau_k| over consecutive samples that both count
        dtau = np.abs(np.diff(TAU, axis=1))
        both = LIVE[1:] & LIVE[:-1]
        self.tv += np.sum(np.where(both, dtau, 0.0), axis=1)
        self.tv_after += np.sum(np.where(both & AFTER[1:] & AFTER[:-1], dtau, 0.0), axis=1)
        if dt.size:
            self._last_dt = float(dt[-1])
        self._last = (float(t[-1]), ae[:, -1].copy(), tau[:, -1].copy(), sat[:, -1].copy(), bool(live[-1]),
                      bool(after[-1]))    # copies: a view would keep the block's arrays

    def _close(self, dt, ae, tau, sat, live, after):
        """Rectangle rule over intervals that start at a counted sample (ae, tau, sat: (3, intervals))."""
        if dt.size == 0:
            return
        d = np.where(live, dt, 0.0)
        self.iae += ae @ d
        tau2d = tau * tau * d
        self.effort += np.sum(tau2d, axis=1)              # integral of tau^2 dt
        self.effort_after += np.sum(np.where(after, tau2d, 0.0), axis=1)
        s = sat > 0.5
        self.t_sat += np.sum(np.where(s, d, 0.0), axis=1)
        self.t_sat_any += float(np.sum(np.where(s.any(axis=0), d, 0.0)))
        self.t_live += float(d.sum())

    def result(self, arrivals=(), complete=False, duration=None, misses=(), outliers=0, circling=False,
               arrival_distances=()):
        """The metrics dict (see run_metrics), the open interval closed as held. arrivals:
        [(t, waypoint index)]; misses: [(waypoint index, miss distance [m])]; arrival_distances:
        [(waypoint index, distance as reached [m])]."""
        iae, effort, t_sat = self.iae.copy(), self.effort.copy(), self.t_sat.copy()
        effort_after, t_sat_any, t_live = self.effort_after.copy(), self.t_sat_any, self.t_live
        if self._last is not None and self._last[4]:      # the last counted step holds for the interval before
            _, lae, ltau, lsat, _, lafter = self._last
            iae += lae * self._last_dt
            effort += ltau * ltau * self._last_dt
            if lafter:
                effort_after += ltau * ltau * self._last_dt
            t_sat += np.where(lsat > 0.5, self._last_dt, 0.0)
            t_sat_any += self._last_dt if (lsat > 0.5).any() else 0.0
            t_live += self._last_dt
        n = max(self.n_use, 1)
        rms_after = np.sqrt(self.sum_e2_after / self.n_after) if self.n_after else np.full(3, math.nan)
        rms_steady = np.sqrt(self.sum_e2_steady / self.n_steady) if self.n_steady else np.full(3, math.nan)
        out = {"duration": float(duration if duration is not None else
                                 (self._last[0] - self.t0 if self._last is not None else 0.0)),
               "t_start": float(self.t0) if self.t0 is not None else 0.0,     # stamp of the first step [s]
               "steps": int(self.n), "t_transient": self.t_transient, "t_settle": self.t_settle,
               "steady_steps": int(self.n_steady), "complete": bool(complete), "non_finite_steps": int(self.non_finite)}
        for i, dof in enumerate(DOF_NAMES):
            out[dof] = {
                "rms": float(np.sqrt(self.sum_e2[i] / n)),
                "iae": float(iae[i]),
                "max_abs": float(self.max_abs[i]),
                "rms_after_transient": float(rms_after[i]),
                "max_abs_after_transient": float(self.max_after[i]) if self.n_after else math.nan,
                "rms_steady": float(rms_steady[i]),
                "max_abs_steady": float(self.max_steady[i]) if self.n_steady else math.nan,
                "max_abs_tau": float(self.max_tau[i]),
                "effort_int_tau2": float(effort[i]),
                "effort_after_transient": float(effort_after[i]),
                "total_variation": float(self.tv[i]),
                "total_variation_after_transient": float(self.tv_after[i]),
                "time_saturated": float(t_sat[i]),
                "saturated_share": float(t_sat[i] / t_live) if t_live > 0 else 0.0,
            }
        out["saturated_share_any"] = float(t_sat_any / t_live) if t_live > 0 else 0.0
        out["legs"] = [{"waypoint": k, "steps": c, **{d: float(np.sqrt(s2[i] / c)) for i, d in enumerate(DOF_NAMES)}}
                       for k, (c, s2) in sorted(self.legs.items())]
        out["cross_track_rms"] = float(np.sqrt(self.ct_sum2 / n)) if self.n_use else 0.0
        if self.att is not None:
            out["max_abs_roll"], out["max_abs_pitch"], out["min_depth"] = self.att
        dist = {int(k): float(d) for k, d in arrival_distances}
        out["waypoint_arrivals"] = [{"waypoint": int(k), "t": float(ta), "distance": dist.get(int(k), math.nan)}
                                    for ta, k in arrivals]
        out["waypoint_misses"] = [{"waypoint": int(k), "distance": float(d)} for k, d in misses]
        out["outcome"] = outcome_of(complete, len(out["waypoint_misses"]))
        out["odom_outliers"] = int(outliers)
        out["circling"] = bool(circling)
        out["effort_components"] = list(self.components)
        out["judged_on"] = "odometry"
        if self.measured is not None:     # the figures above are the true state's; the odometry's beside them
            out["judged_on"] = "true state"
            mm = self.measured.result(arrivals, complete, duration, misses, outliers, circling, arrival_distances)
            out["measured"] = {k: mm[k] for k in (*DOF_NAMES, "waypoint_misses", "waypoint_arrivals", "max_abs_roll",
                                                  "max_abs_pitch", "min_depth", "outcome") if k in mm}
        if self.judge is not None and self.judge.steps:
            j = self.judge.result()
            out.update({k: j[k] for k in ("spheres", "sphere_margin_min", "path_error_rms", "path_error_max",
                                          "energy", "distance", "energy_per_km")})
            out["acceptance_radius"] = self.judge.R
            short = sorted(k for k in self.judge.legs if k not in self.legs)    # no steady sample on them
            out["short_legs"] = short
            out["path_error_rms_short_legs"] = self.judge.path_error_rms_over(short)
            if self.measured is not None:   # the waypoints judged on the true track (arrivals: the guidance's times)
                out["waypoint_misses"] = [{"waypoint": int(k), "distance": float(d)} for k, d in j["misses"]]
                missed = {k for k, _ in j["misses"]}
                out["waypoint_arrivals"] = [a for a in out["waypoint_arrivals"] if a["waypoint"] not in missed]
                out["outcome"] = outcome_of(complete, len(out["waypoint_misses"]))
        return out


def dof_metrics(t, e, tau, sat, t_transient, t_settle=T_SETTLE):
    """Metrics of one DOF: error e (x~), command tau, saturation flags sat (booleans)."""
    t = np.asarray(t, dtype=float)
    col = lambda a: np.repeat(np.asarray(a, dtype=float).reshape(-1, 1), 3, axis=1)  # noqa: E731
    acc = MetricsAccumulator(t_transient, t_settle)
    acc.add(t, col(e), col(tau), col(sat), np.zeros(t.size))
    return acc.result()[DOF_NAMES[0]]


def run_metrics(t, errors, taus, sats, cross_track, arrivals, complete, t_transient=T_TRANSIENT, misses=(),
                outliers=0, circling=False, att=None, target=None, t_settle=T_SETTLE, arrival_distances=(),
                components=("X", "Z", "N"), nav=None, truth=None, wrench=None, route=None):
    """Metrics of a run. errors, taus, sats: (K, 3) for surge, heave, yaw; arrivals: [(t, wp index)];
    misses: [(wp index, miss distance)]; att: (K, 3) roll, pitch, depth (optional); target: (K,)
    the waypoint approached at each step. A complete run's last step is its terminal sample.
    nav, truth (K, 13), wrench (K, 6), route: see MetricsAccumulator."""
    t = np.asarray(t, dtype=float)
    done = np.zeros(t.size, bool)
    if complete and t.size:
        done[-1] = True
    acc = MetricsAccumulator(t_transient, t_settle, components, route)
    acc.add(t, errors, taus, sats, cross_track, att, target, done, nav, truth, wrench)
    return acc.result(arrivals, complete, misses=misses, outliers=outliers, circling=circling,
                      arrival_distances=arrival_distances)


def format_table(metrics):
    """A markdown table of a run's metrics."""
    rows = ["| DOF | RMS | steady RMS | IAE | max abs | int tau^2 dt (after transient) | total variation (after "
            "transient) | time saturated [s] |", "|---|---|---|---|---|---|---|---|"]
    for dof in DOF_NAMES:
        m = metrics[dof]
        rows.append(f"| {dof} [{ERROR_UNITS[dof]}] | {m['rms']:.4g} | {m['rms_steady']:.4g} | {m['iae']:.4g} | "
                    f"{m['max_abs']:.4g} | {m['effort_int_tau2']:.4g} ({m['effort_after_transient']:.4g}) | "
                    f"{m['total_variation']:.4g} ({m['total_variation_after_transient']:.4g}) | "
                    f"{m['time_saturated']:.3g} |")
    # arrival times after the run's start: a wall-clock log (a real driver's stamps) starts at its epoch time
    t0 = metrics.get("t_start", 0.0)
    arr = ", ".join(f"wp{a['waypoint'] + 1} at {a['t'] - t0:.1f} s" for a in metrics["waypoint_arrivals"])
    miss = ", ".join(f"wp{a['waypoint'] + 1} by {a['distance']:.2f} m" for a in metrics.get("waypoint_misses", ()))
    outcome = metrics.get("outcome", "complete" if metrics["complete"] else "not_complete")
    rows.append("")
    rows.append(f"steady: after {metrics['t_transient']:g} s and {metrics['t_settle']:g} s after each waypoint "
                f"switch, the terminal sample excluded ({metrics['steady_steps']} steps)")
    rows.append(f"cross-track RMS {metrics['cross_track_rms']:.4g} m; mission {OUTCOME_TEXT[outcome]} after "
                f"{metrics['duration']:.1f} s; reached: {arr or 'none'}; missed: {miss or 'none'}")
    if "max_abs_roll" in metrics:
        rows.append(f"attitude: max |roll| {metrics['max_abs_roll']:.3g} rad, max |pitch| "
                    f"{metrics['max_abs_pitch']:.3g} rad; shallowest depth {metrics['min_depth']:.3g} m "
                    "(negative: above the surface)")
    if "path_error_rms" in metrics:
        margins = ", ".join(f"wp{s['waypoint'] + 1} {s['margin']:+.2f}" for s in metrics["spheres"])
        rows.append(f"track: distance from the path RMS {metrics['path_error_rms']:.3g} m (max "
                    f"{metrics['path_error_max']:.3g} m); sphere margins [m, negative: outside] {margins}; energy "
                    f"{metrics['energy']:.4g} J over {metrics['distance']:.4g} m ({metrics['energy_per_km']:.4g} J/km)")
    rows.append("judged on: " + metrics.get("judged_on", "odometry")
                + (" (the odometry was not the truth: noise, or a navigation filter; the ground truth is what the "
                   "vehicle did)"
                   if metrics.get("judged_on") == "true state" else ""))
    mm = metrics.get("measured")
    if mm:
        miss_m = ", ".join(f"wp{a['waypoint'] + 1} by {a['distance']:.2f} m" for a in mm.get("waypoint_misses", ()))
        rows.append("measured (odometry): steady RMS " + ", ".join(
            f"{d} {mm[d]['rms_steady']:.4g} {ERROR_UNITS[d]}" for d in DOF_NAMES) + f"; the guidance counted "
            f"{len(mm.get('waypoint_arrivals', ()))} reached, missed: {miss_m or 'none'}")
    faults = []
    if metrics.get("circling"):
        faults.append("CIRCLING (a leg's net heading change beyond circling_angle)")
    if metrics.get("odom_outliers"):
        faults.append(f"{metrics['odom_outliers']} odometry outlier(s) ignored by the guidance")
    if metrics.get("non_finite_steps"):
        faults.append(f"{metrics['non_finite_steps']} step(s) with a non-finite error or command")
    if faults:
        rows.append("faults: " + "; ".join(faults))
    return "\n".join(rows)


OUTCOME_TEXT = {"complete": "complete (every waypoint reached)", "complete_with_misses": "COMPLETE WITH MISSES",
                "not_complete": "NOT complete"}


def navigation_errors(nav, nav_true):
    """(horizontal |(x, y) - truth| [m], depth error [m], |yaw error| [rad]) per sample of NAV_FIELDS rows."""
    e = np.asarray(nav, dtype=float) - np.asarray(nav_true, dtype=float)
    return np.hypot(e[:, 1], e[:, 2]), e[:, 3], np.abs(wrap_pi(e[:, 6]))


def navigation_metrics(t, nav, nav_true, nav_var=None):
    """How well the odometry (a navigation filter's estimate) knew where the vehicle was: nav and nav_true
    (K, 13) NAV_FIELDS rows. Horizontal error RMS, max and at the end [m]; depth error RMS and max [m]; yaw
    error RMS and max [rad]. With nav_var (K, 15), the filter's variances (nav_filter.STATE): its horizontal
    1-sigma sqrt(var_x + var_y) at the end, and the share of samples whose horizontal error is within 2 sigma."""
    t = np.asarray(t, dtype=float)
    horiz, depth, yaw = navigation_errors(nav, nav_true)
    out = {"duration": float(t[-1] - t[0]),
           "horizontal_error_rms": float(np.sqrt(np.mean(horiz ** 2))), "horizontal_error_max": float(horiz.max()),
           "horizontal_error_final": float(horiz[-1]),
           "depth_error_rms": float(np.sqrt(np.mean(depth ** 2))), "depth_error_max": float(np.abs(depth).max()),
           "yaw_error_rms": float(np.sqrt(np.mean(yaw ** 2))), "yaw_error_max": float(yaw.max())}
    if nav_var is not None:
        sigma_h = np.sqrt(nav_var[:, 0] + nav_var[:, 1])
        out.update(horizontal_sigma_final=float(sigma_h[-1]), within_2_sigma=float(np.mean(horiz <= 2.0 * sigma_h)))
    return out


def format_navigation(n):
    sigma = (f" (the filter's sigma {n['horizontal_sigma_final']:.3g} m; within 2 sigma "
             f"{100 * n['within_2_sigma']:.0f} % of the time)") if "within_2_sigma" in n else ""
    return (f"navigation (odometry - true state): horizontal error RMS {n['horizontal_error_rms']:.3g} m, "
            f"max {n['horizontal_error_max']:.3g} m, at the end {n['horizontal_error_final']:.3g} m{sigma}; "
            f"depth RMS {n['depth_error_rms']:.3g} m; yaw RMS {math.degrees(n['yaw_error_rms']):.3g} deg, "
            f"max {math.degrees(n['yaw_error_max']):.3g} deg")
