"""mission_report: metrics tables and the paper's figures from one or more recorded runs.

Figures (PNG, several runs overlaid so SMC and FSMC compare in one picture):
  trajectory_vertical.png   x-z plane, actual against the waypoint route (figs. 11, 15)
  tracking_<dof>.png        per DOF: actual and desired, error, control effort (figs. 4-10, 12-14)
  fuzzy_weights.png         the five weights B of each DOF over time (fig. 16)
Tables: report.md (markdown) and metrics.json.
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np

from ..core.metrics import DOF_NAMES, ERROR_UNITS, format_table
from .reader import BagReadError, read_bag
from .runlog_io import runlog_from_bag

ACTUAL = {"surge": (7, 4, "u [m/s]"), "heave": (3, 2, "z [m, down]"), "yaw": (6, 0, "psi [rad]")}
TAU_COL = {"surge": (0, "tau_X [N]"), "heave": (2, "tau_Z [N]"), "yaw": (5, "tau_N [N m]")}


def label_of(bag):
    p = bag.params() or {}
    c, pl = p.get("fsmc_controller", {}), p.get("plant_sim", {})
    if c:
        d = pl.get("disturbance", "?")
        return f"{c.get('mode')}, " + ("no disturbance" if d == "none" else f"{d} disturbance")
    return bag.path.stem


def waypoints_of(bag):
    p = (bag.params() or {}).get("los_guidance", {})
    w = p.get("waypoints")
    return np.array(w, dtype=float).reshape(-1, 3) if w else None


def load_runs(paths, namespace=None, quiet=True):
    runs = []
    for path in paths:
        bag = path if hasattr(path, "messages") else read_bag(path)
        if bag.truncated and not quiet:
            print(f"mission_report: warning: {bag.path} is truncated ({bag.problem}); "
                  f"reporting its {len(bag.messages)} readable messages", file=sys.stderr)
        prog = None
        if not quiet and len(bag.messages) > 20000:
            from tqdm import tqdm
            prog = lambda it: tqdm(it, desc=f"decoding {bag.path.name}", unit="msg", leave=False)  # noqa: E731
        res = runlog_from_bag(bag, namespace, prog).to_result()
        if res.t.size == 0:
            raise BagReadError(f"{bag.path}: no complete control step in the log")
        runs.append((bag, res))
    return runs


def _figures(runs, labels, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    files = {}
    # vertical plane (figs. 11, 15)
    fig, ax = plt.subplots(figsize=(8, 3.6))
    wps = waypoints_of(runs[0][0])
    if wps is not None:
        ax.plot(wps[:, 0], wps[:, 2], "k--o", lw=1, ms=4, label="desired route")
    for (bag, r), lab in zip(runs, labels):
        ax.plot(r.nav[:, 1], r.nav[:, 3], lw=1.2, label=lab)
    ax.invert_yaxis()
    ax.set_xlabel("x (north) [m]")
    ax.set_ylabel("z (depth) [m]")
    ax.set_title("Vertical-plane trajectory")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    files["trajectory"] = out / "trajectory_vertical.png"
    fig.savefig(files["trajectory"], dpi=120)
    plt.close(fig)
    # per DOF tracking (figs. 4-10, 12-14)
    for i, dof in enumerate(DOF_NAMES):
        a_col, d_col, ylab = ACTUAL[dof]
        t_col, tlab = TAU_COL[dof]
        fig, axs = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
        for k, ((bag, r), lab) in enumerate(zip(runs, labels)):
            actual = r.nav[:, a_col]
            axs[0].plot(r.t, actual, lw=1.1, label=f"{lab}")
            if k == 0:
                axs[0].plot(r.t, r.ref[:, d_col], "k--", lw=0.9, label="desired")
            axs[1].plot(r.t, r.error[:, i], lw=1.0, label=lab)
            axs[2].plot(r.t, r.tau[:, t_col], lw=0.8, label=lab)
        axs[0].set_ylabel(ylab)
        axs[1].set_ylabel(f"error [{ERROR_UNITS[dof]}]")
        axs[2].set_ylabel(tlab)
        axs[2].set_xlabel("t [s]")
        axs[0].set_title(f"{dof}: tracking, error and control effort")
        for a in axs:
            a.grid(alpha=0.3)
        axs[0].legend(fontsize=8)
        fig.tight_layout()
        files[f"tracking_{dof}"] = out / f"tracking_{dof}.png"
        fig.savefig(files[f"tracking_{dof}"], dpi=110)
        plt.close(fig)
    # fuzzy weights (fig. 16)
    fuzzy = [(r, lab) for (bag, r), lab in zip(runs, labels) if np.any(r.B != 0.0)]
    if fuzzy:
        fig, axs = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
        styles = ["-", "--", ":", "-."]
        for k, (r, lab) in enumerate(fuzzy):
            for i, dof in enumerate(DOF_NAMES):
                for j in range(r.B.shape[2]):
                    axs[i].plot(r.t, r.B[:, i, j], styles[k % 4], lw=1.0,
                                label=f"B{j + 1}" + (f" {lab}" if len(fuzzy) > 1 else ""))
        for i, dof in enumerate(DOF_NAMES):
            axs[i].set_ylabel(f"{dof} B [{'N m' if dof == 'yaw' else 'N'}]")
            axs[i].grid(alpha=0.3)
        axs[0].legend(fontsize=7, ncol=5)
        axs[0].set_title("Fuzzy adaptive weights B (eq. 18)")
        axs[2].set_xlabel("t [s]")
        fig.tight_layout()
        files["fuzzy_weights"] = out / "fuzzy_weights.png"
        fig.savefig(files["fuzzy_weights"], dpi=110)
        plt.close(fig)
    return files


def comparison_table(metrics, labels):
    rows = ["| run | DOF | RMS after transient | max abs | int tau^2 dt | total variation | time saturated [s] |",
            "|---|---|---|---|---|---|---|"]
    for m, lab in zip(metrics, labels):
        for dof in DOF_NAMES:
            d = m[dof]
            rows.append(f"| {lab} | {dof} | {d['rms_after_transient']:.4g} | {d['max_abs']:.4g} | "
                        f"{d['effort_int_tau2']:.4g} | {d['total_variation']:.4g} | {d['time_saturated']:.3g} |")
    return "\n".join(rows)


def write_report(paths, out, labels=None, namespace=None, quiet=True):
    """Report of the runs in `paths` (files, bag directories or read Bags) into directory `out`."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    runs = load_runs(paths, namespace, quiet)
    labels = list(labels) if labels else [label_of(b) for b, _ in runs]
    metrics = [r.metrics() for _, r in runs]
    files = _figures(runs, labels, out)
    doc = ["# Mission report", ""]
    for (bag, r), m, lab in zip(runs, metrics, labels):
        doc += [f"## {lab}", "", f"log: `{bag.path}`" + (f" (truncated: {bag.problem})" if bag.truncated else ""),
                "", format_table(m), ""]
    if len(runs) > 1:
        doc += ["## Comparison", "", comparison_table(metrics, labels), ""]
    doc += ["## Figures", ""] + [f"![{k}]({Path(f).name})" for k, f in files.items()] + [""]
    files["markdown"] = out / "report.md"
    files["markdown"].write_text("\n".join(doc))
    files["json"] = out / "metrics.json"
    files["json"].write_text(json.dumps([{"label": lab, "log": str(b.path), "truncated": b.truncated, **m}
                                         for (b, _), m, lab in zip(runs, metrics, labels)], indent=2))
    return files


def main(argv=None):
    ap = argparse.ArgumentParser(prog="mission_report", description=__doc__.split("\n\n")[0])
    ap.add_argument("logs", nargs="+", help="MCAP files or bag directories")
    ap.add_argument("--out", default="report", help="output directory (default ./report)")
    ap.add_argument("--labels", default=None, help="comma-separated labels, one per log")
    ap.add_argument("--namespace", default=None, help="vehicle namespace in the logs, e.g. /auv1")
    a = ap.parse_args(argv)
    labels = a.labels.split(",") if a.labels else None
    if labels and len(labels) != len(a.logs):
        print("mission_report: error: --labels needs one label per log", file=sys.stderr)
        return 2
    try:
        files = write_report(a.logs, a.out, labels, a.namespace, quiet=False)
    except BagReadError as exc:
        print(f"mission_report: error: {exc}", file=sys.stderr)
        return 2
    print(Path(files["markdown"]).read_text().split("## Figures")[0].rstrip())
    print(f"\nreport: {files['markdown']}; figures and metrics.json in {Path(a.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
