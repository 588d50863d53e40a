"""Tracking and control-effort metrics of a run (per DOF: surge, heave, yaw).

Inputs are uniformly or non-uniformly sampled series; integrals use the rectangle rule
with the command held over each interval (as the plant applies it).
"""
import numpy as np

DOF_NAMES = ("surge", "heave", "yaw")
ERROR_UNITS = {"surge": "m/s", "heave": "m", "yaw": "rad"}


def _hold_dt(t):
    dt = np.diff(t)
    return np.append(dt, dt[-1] if dt.size else 0.0)


def dof_metrics(t, e, tau, sat, t_transient):
    """Metrics of one DOF: error e (x~), command tau, saturation flags sat (booleans)."""
    t, e, tau, sat = (np.asarray(a, dtype=float) for a in (t, e, tau, sat))
    dt = _hold_dt(t)
    after = t >= t[0] + t_transient
    ea = e[after] if after.any() else e[-1:]
    return {
        "rms": float(np.sqrt(np.mean(e ** 2))),
        "iae": float(np.sum(np.abs(e) * dt)),
        "max_abs": float(np.max(np.abs(e))),
        "rms_after_transient": float(np.sqrt(np.mean(ea ** 2))),
        "max_abs_after_transient": float(np.max(np.abs(ea))),
        "effort_int_tau2": float(np.sum(tau ** 2 * dt)),           # integral of tau^2 dt
        "total_variation": float(np.sum(np.abs(np.diff(tau)))),    # chattering: sum |tau_{k+1} - tau_k|
        "time_saturated": float(np.sum(dt[sat > 0.5])),
    }


def run_metrics(t, errors, taus, sats, cross_track, arrivals, complete, t_transient=20.0):
    """Metrics of a run. errors, taus, sats: (K, 3) for surge, heave, yaw; arrivals: [(t, wp index)]."""
    t = np.asarray(t, dtype=float)
    errors, taus, sats = (np.asarray(a, dtype=float) for a in (errors, taus, sats))
    out = {"duration": float(t[-1] - t[0]) if t.size else 0.0, "steps": int(t.size),
           "t_transient": float(t_transient), "complete": bool(complete)}
    for i, dof in enumerate(DOF_NAMES):
        out[dof] = dof_metrics(t, errors[:, i], taus[:, i], sats[:, i], t_transient)
    ct = np.asarray(cross_track, dtype=float)
    out["cross_track_rms"] = float(np.sqrt(np.mean(ct ** 2))) if ct.size else 0.0
    out["waypoint_arrivals"] = [{"waypoint": int(k), "t": float(ta)} for ta, k in arrivals]
    return out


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
    rows.append("")
    rows.append(f"cross-track RMS {metrics['cross_track_rms']:.4g} m; mission "
                f"{'complete' if metrics['complete'] else 'NOT complete'} after {metrics['duration']:.1f} s; "
                f"arrivals: {arr or 'none'}")
    return "\n".join(rows)
