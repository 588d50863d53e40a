"""Tracking and control-effort metrics of a run (per DOF: surge, heave, yaw).

Inputs are uniformly or non-uniformly sampled series; integrals use the rectangle rule
with the command held over each interval (as the plant applies it).
"""
import numpy as np

from .guidance import outcome_of

DOF_NAMES = ("surge", "heave", "yaw")
ERROR_UNITS = {"surge": "m/s", "heave": "m", "yaw": "rad"}


class MetricsAccumulator:
    """The metrics of a run, fed in blocks of steps as they come (bounded memory for a run of
    any length); run_metrics() is this with one block, so there is one implementation.

    Per step: t [s], e (3,) x~ per DOF, tau (3,) the command of each DOF, sat (3,) saturation
    flags, ct the cross-track error [m]. A step's interval is held until the next step's t
    (the rectangle rule with the command held, as the plant applies it); the last step holds
    for the interval before it."""

    def __init__(self, t_transient=20.0):
        self.t_transient = float(t_transient)
        self.n, self.t0 = 0, None
        z = lambda: np.zeros(3)  # noqa: E731
        self.sum_e2, self.max_abs, self.iae = z(), z(), z()
        self.n_after, self.sum_e2_after, self.max_after = 0, z(), z()
        self.effort, self.tv, self.t_sat = z(), z(), z()
        self.ct_sum2 = 0.0
        self.att = None          # max |roll|, max |pitch| [rad], min depth [m] (negative: above the surface)
        self._last = None        # (t, |e|, tau, sat) of the latest step, whose interval is still open
        self._last_dt = 0.0

    def add(self, t, e, tau, sat, ct, att=None):
        """A block of m steps: t (m,), e (m, 3), tau (m, 3), sat (m, 3), ct (m,); att (m, 3):
        roll, pitch [rad] and depth [m] of the vehicle (optional)."""
        t = np.asarray(t, dtype=float).reshape(-1)
        m = t.size
        if m == 0:
            return
        e, tau, sat = (np.asarray(a, dtype=float).reshape(m, 3) for a in (e, tau, sat))
        ae = np.abs(e)
        if self.t0 is None:
            self.t0 = float(t[0])
        self.n += m
        self.sum_e2 += np.sum(e * e, axis=0)
        self.max_abs = np.maximum(self.max_abs, ae.max(axis=0))
        after = t >= self.t0 + self.t_transient
        if after.any():
            self.n_after += int(after.sum())
            self.sum_e2_after += np.sum(e[after] ** 2, axis=0)
            self.max_after = np.maximum(self.max_after, ae[after].max(axis=0))
        self.ct_sum2 += float(np.sum(np.asarray(ct, dtype=float) ** 2))
        if att is not None:
            a = np.asarray(att, dtype=float).reshape(m, 3)
            now = (float(np.abs(a[:, 0]).max()), float(np.abs(a[:, 1]).max()), float(a[:, 2].min()))
            self.att = now if self.att is None else (max(self.att[0], now[0]), max(self.att[1], now[1]),
                                                     min(self.att[2], now[2]))
        # the intervals that this block closes: the open step's and all but the block's last
        if self._last is not None:
            lt, lae, ltau, lsat = self._last
            T = np.concatenate(([lt], t))
            AE, TAU, SAT = np.vstack((lae, ae)), np.vstack((ltau, tau)), np.vstack((lsat, sat))
        else:
            T, AE, TAU, SAT = t, ae, tau, sat
        dt = np.diff(T)
        self._close(dt, AE[:-1], TAU[:-1], SAT[:-1])
        self.tv += np.sum(np.abs(np.diff(TAU, axis=0)), axis=0)   # chattering: sum |tau_{k+1} - tau_k|
        if dt.size:
            self._last_dt = float(dt[-1])
        self._last = (float(t[-1]), ae[-1], tau[-1], sat[-1])

    def _close(self, dt, ae, tau, sat):
        if dt.size == 0:
            return
        d = dt[:, None]
        self.iae += np.sum(ae * d, axis=0)
        self.effort += np.sum(tau * tau * d, axis=0)              # integral of tau^2 dt
        self.t_sat += np.sum(np.where(sat > 0.5, d, 0.0), axis=0)

    def result(self, arrivals=(), complete=False, duration=None, misses=(), outliers=0, circling=False):
        """The metrics dict (see run_metrics), the open interval closed as held. arrivals:
        [(t, waypoint index)]; misses: [(waypoint index, miss distance [m])]."""
        iae, effort, t_sat = self.iae.copy(), self.effort.copy(), self.t_sat.copy()
        if self._last is not None:
            _, lae, ltau, lsat = self._last
            iae += lae * self._last_dt
            effort += ltau * ltau * self._last_dt
            t_sat += np.where(lsat > 0.5, self._last_dt, 0.0)
        n = max(self.n, 1)
        if self.n_after:
            rms_after, max_after = np.sqrt(self.sum_e2_after / self.n_after), self.max_after
        else:   # no step after the transient: the last one stands for it
            last = self._last[1] if self._last is not None else np.zeros(3)
            rms_after, max_after = last, last
        out = {"duration": float(duration if duration is not None else
                                 (self._last[0] - self.t0 if self._last is not None else 0.0)),
               "steps": int(self.n), "t_transient": self.t_transient, "complete": bool(complete)}
        for i, dof in enumerate(DOF_NAMES):
            out[dof] = {
                "rms": float(np.sqrt(self.sum_e2[i] / n)),
                "iae": float(iae[i]),
                "max_abs": float(self.max_abs[i]),
                "rms_after_transient": float(rms_after[i]),
                "max_abs_after_transient": float(max_after[i]),
                "effort_int_tau2": float(effort[i]),
                "total_variation": float(self.tv[i]),
                "time_saturated": float(t_sat[i]),
            }
        out["cross_track_rms"] = float(np.sqrt(self.ct_sum2 / self.n)) if self.n else 0.0
        if self.att is not None:
            out["max_abs_roll"], out["max_abs_pitch"], out["min_depth"] = self.att
        out["waypoint_arrivals"] = [{"waypoint": int(k), "t": float(ta)} for ta, k in arrivals]
        out["waypoint_misses"] = [{"waypoint": int(k), "distance": float(d)} for k, d in misses]
        out["outcome"] = outcome_of(complete, len(out["waypoint_misses"]))
        out["odom_outliers"] = int(outliers)
        out["circling"] = bool(circling)
        return out


def dof_metrics(t, e, tau, sat, t_transient):
    """Metrics of one DOF: error e (x~), command tau, saturation flags sat (booleans)."""
    t = np.asarray(t, dtype=float)
    col = lambda a: np.repeat(np.asarray(a, dtype=float).reshape(-1, 1), 3, axis=1)  # noqa: E731
    acc = MetricsAccumulator(t_transient)
    acc.add(t, col(e), col(tau), col(sat), np.zeros(t.size))
    return acc.result()[DOF_NAMES[0]]


def run_metrics(t, errors, taus, sats, cross_track, arrivals, complete, t_transient=20.0, misses=(), outliers=0,
                circling=False, att=None):
    """Metrics of a run. errors, taus, sats: (K, 3) for surge, heave, yaw; arrivals: [(t, wp index)];
    misses: [(wp index, miss distance)]; att: (K, 3) roll, pitch, depth (optional)."""
    acc = MetricsAccumulator(t_transient)
    acc.add(t, errors, taus, sats, cross_track, att)
    return acc.result(arrivals, complete, misses=misses, outliers=outliers, circling=circling)


def succeeded(metrics):
    """The mission reached every waypoint inside its sphere and did not circle."""
    return metrics.get("outcome") == "complete" and not metrics.get("circling", False)


def format_table(metrics):
    """A markdown table of a run's metrics."""
    rows = ["| DOF | RMS | IAE | max abs | RMS after transient | int tau^2 dt | total variation | time saturated [s] |",
            "|---|---|---|---|---|---|---|---|"]
    for dof in DOF_NAMES:
        m = metrics[dof]
        rows.append(f"| {dof} [{ERROR_UNITS[dof]}] | {m['rms']:.4g} | {m['iae']:.4g} | {m['max_abs']:.4g} | "
                    f"{m['rms_after_transient']:.4g} | {m['effort_int_tau2']:.4g} | {m['total_variation']:.4g} | "
                    f"{m['time_saturated']:.3g} |")
    arr = ", ".join(f"wp{a['waypoint'] + 1} at {a['t']:.1f} s" for a in metrics["waypoint_arrivals"])
    miss = ", ".join(f"wp{a['waypoint'] + 1} by {a['distance']:.2f} m" for a in metrics.get("waypoint_misses", ()))
    outcome = metrics.get("outcome", "complete" if metrics["complete"] else "not_complete")
    rows.append("")
    rows.append(f"cross-track RMS {metrics['cross_track_rms']:.4g} m; mission {OUTCOME_TEXT[outcome]} after "
                f"{metrics['duration']:.1f} s; reached: {arr or 'none'}; missed: {miss or 'none'}")
    if "max_abs_roll" in metrics:
        rows.append(f"attitude: max |roll| {metrics['max_abs_roll']:.3g} rad, max |pitch| "
                    f"{metrics['max_abs_pitch']:.3g} rad; shallowest depth {metrics['min_depth']:.3g} m "
                    "(negative: above the surface)")
    faults = []
    if metrics.get("circling"):
        faults.append("CIRCLING (a leg's net heading change beyond circling_angle)")
    if metrics.get("odom_outliers"):
        faults.append(f"{metrics['odom_outliers']} odometry outlier(s) ignored by the guidance")
    if faults:
        rows.append("faults: " + "; ".join(faults))
    return "\n".join(rows)


OUTCOME_TEXT = {"complete": "complete (every waypoint reached)", "complete_with_misses": "COMPLETE WITH MISSES",
                "not_complete": "NOT complete"}
