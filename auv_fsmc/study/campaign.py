"""Robustness campaigns: N scenarios drawn around a base scenario, every mode flying the same
N (paired), run through the core's batch engine; per mode the failures by reason, and per
pair of modes the per-scenario ratios (study/stats.py).

Each scenario is a list of parameter overrides drawn from its own seed, relative to the base
(the disturbance amplitudes scaled, a current added to the base's, the estimate scales
multiplied), and the vehicles of a batch do not influence each other. A failed run's cause is
"guidance" when it only missed waypoints that the guidance's reference, flown exactly, misses
too (core/guidance_check.py), else "control", so a scenario's result
depends on nothing but (base, campaign seed, index, mode): however the scenarios are cut into
batches, and whether the batches run in the local process pool or on Dask
(`dask.distributed`, the `dask` extra: a local cluster, or a scheduler address to scale out),
the results are identical. A base on the 6-DOF model runs its scenarios one by one.
"""
import argparse
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from ..core import kernels
from ..core.batch import simulate_batch
from ..core.control import MODES
from ..core.errors import ConfigError
from ..core.failures import REASONS, failure_reasons, measured_view
from ..core.guidance_check import cause, reference_misses
from ..core.metrics import DOF_NAMES
from ..core.scenario import Scenario
from ..core.simulator import simulate
from ..nodes.isolation import claim_out_dir, new_run_dir

BATCH = 200   # scenarios stepped together per process (logs: about 1.1 GB per 1,000 vehicles of a 400 s run)
ROW_METRICS = ("rms_steady", "rms_after_transient", "max_abs_steady", "max_abs_tau", "effort_int_tau2",
               "effort_after_transient",
               "total_variation", "total_variation_after_transient", "saturated_share")


def draw(campaign_seed, index, base=None):
    """The overrides of scenario `index` around the validated Scenario `base` (default: the
    paper's disturbed case): disturbance amplitude ×U(0.5, 1.5) and phase U(−π, π), a current
    N(0, 0.1) m/s per horizontal axis added to the base's plus Gauss–Markov (σ U(0, 0.05)),
    estimate scales ×U(0.7, 1.3), initial offsets ±1 m, 0-0.5 m depth, ±0.3 rad heading,
    odometry noise up to 2 cm and 0.005 rad above the base's, and the plant's own seed. With navigation in
    the loop (nav_sensors.enabled), drawn after those (so the other draws stay as they were): the sensors'
    seed, and the filter's initial estimate, the drawn start plus a draw of its initial covariance."""
    base = base or Scenario.from_params_file(None, {"plant_sim": {"disturbance": "paper"}})
    p, c = base.plant, base.controller
    rng = np.random.default_rng([campaign_seed, index])
    scale = rng.uniform(0.5, 1.5)
    cur = rng.normal(0.0, 0.1, 2)
    x0 = p["initial_position_ned"]
    out = {
        "plant_sim": {
            "disturbance": "paper",
            "disturbance_amplitude": [a * scale for a in p["disturbance_amplitude"]],
            "disturbance_phase": float(rng.uniform(-math.pi, math.pi)),
            "current_ned": [p["current_ned"][0] + float(cur[0]), p["current_ned"][1] + float(cur[1]),
                            p["current_ned"][2]],
            "current_mu": 0.05, "current_sigma": float(rng.uniform(0.0, 0.05)),
            "initial_position_ned": [x0[0] + float(rng.uniform(-1, 1)), x0[1] + float(rng.uniform(-1, 1)),
                                     x0[2] + float(rng.uniform(0, 0.5))],
            "initial_euler": [0.0, 0.0, p["initial_euler"][2] + float(rng.uniform(-0.3, 0.3))],
            "noise_position": p["noise_position"] + float(rng.uniform(0.0, 0.02)),
            "noise_angle": p["noise_angle"] + float(rng.uniform(0.0, 0.005)),
            "seed": int(rng.integers(0, 2**31 - 1)),
        },
        "fsmc_controller": {f"estimate_scale.{k}": c[f"estimate_scale.{k}"] * float(rng.uniform(0.7, 1.3))
                            for k in ("inertia", "damping", "coriolis")},
    }
    if base.navigation:
        sd = np.sqrt(base.nav_filter["initial_estimate_covariance"])
        start = out["plant_sim"]["initial_position_ned"] + [0.0, 0.0, out["plant_sim"]["initial_euler"][2]]
        est = list(base.nav_filter["initial_state"])
        for slot, true in zip((0, 1, 2, 3, 4, 5), start):
            est[slot] = true + float(sd[slot] * rng.standard_normal())
        out["nav_sensors"] = {"seed": int(rng.integers(0, 2**31 - 1))}
        out["nav_filter"] = {"initial_state": est}
    return out


CAUSES = ("guidance", "navigation", "control")


def failure_cause(reasons, missed, guidance_missed, odometry_missed=None):
    """None for a run that succeeded. A run that failed only by missing waypoints (on the true track) is
    "guidance" when a vehicle flying the reference exactly misses each of them too (core/guidance_check.py),
    "navigation" when the rest were reached by the odometry's account (the guidance, fed noisy odometry, saw the
    vehicle inside a sphere the true track never entered); "control" otherwise. odometry_missed: the waypoints
    missed by the odometry's account (None: the run was judged on the odometry)."""
    if not reasons:
        return None
    if reasons != ["missed_waypoint"]:
        return "control"
    rest = cause(missed, guidance_missed)[1]
    if not rest:
        return "guidance"
    if odometry_missed is not None and not set(rest) & set(odometry_missed):
        return "navigation"
    return "control"


def _row(index, mode, m, guidance_missed=()):
    reasons = failure_reasons(m)
    missed = [x["waypoint"] for x in m["waypoint_misses"]]
    odo = [x["waypoint"] for x in m["measured"]["waypoint_misses"]] if "measured" in m else None
    row = {"index": index, "mode": mode, "outcome": m["outcome"], "complete": m["complete"],
           "circling": m["circling"], "reasons": reasons, "succeeded": not reasons, "duration": m["duration"],
           "cross_track_rms": m["cross_track_rms"], "missed": missed, "guidance_missed": list(guidance_missed),
           "cause": failure_cause(reasons, missed, guidance_missed, odo), "saturated_share_any": m["saturated_share_any"],
           "judged_on": m["judged_on"], "measured_succeeded": not failure_reasons(measured_view(m))}
    for k in ("path_error_rms", "sphere_margin_min", "energy_per_km"):
        row[k] = m.get(k, math.nan)
    for d in DOF_NAMES:
        for k in ROW_METRICS:
            row[f"{d}.{k}"] = m[d][k]
    for k in ("max_abs_roll", "max_abs_pitch", "min_depth"):
        if k in m:
            row[k] = m[k]
    return row


def _overrides(base_overrides, mode):
    ov = {node: dict(v) for node, v in (base_overrides or {}).items()}
    ov.setdefault("fsmc_controller", {})["mode"] = mode
    return ov


def scenario(params_file, seed, index, mode, base_overrides=None, base=None):
    """Scenario `index` of a campaign around params_file + base_overrides ({node: {name: value}});
    base: that Scenario, if already built."""
    base = base or Scenario.from_params_file(params_file, _overrides(base_overrides, mode))
    return base.replaced(draw(seed, index, base))


def run_batch(task):
    """(params_file, base overrides as JSON, campaign_seed, indices, mode) -> one flat dict of
    metrics per scenario, all scenarios stepped together by the batch engine (the paper model)
    or one after the other (any other model, and navigation in the loop)."""
    params_file, ov_json, seed, indices, mode = task
    ov = json.loads(ov_json)
    base = Scenario.from_params_file(params_file, _overrides(ov, mode))
    scs = [scenario(params_file, seed, i, mode, ov, base) for i in indices]
    gmiss = reference_misses(scs)[0]       # the guidance's geometry, the same for every mode
    if scs[0].plant["model"] == "paper" and not scs[0].navigation:    # a filter runs per vehicle
        res = simulate_batch(scs, workers=1)      # a campaign's batches are its processes already
        return [_row(i, mode, res.metrics(j), gmiss[j]) for j, i in enumerate(indices)]
    return [_row(i, mode, simulate(sc).metrics(), gm) for i, sc, gm in zip(indices, scs, gmiss)]


def tasks(n, seed=1, modes=MODES, params_file=None, batch=BATCH, overrides=None):
    """The campaign cut into batches of at most `batch` scenarios, per mode (overrides: the base
    scenario's, {node: {name: value}}, on top of params_file)."""
    ov = json.dumps(overrides or {}, sort_keys=True)
    return [(str(params_file) if params_file else None, ov, seed, tuple(range(i, min(i + batch, n))), mode)
            for mode in modes for i in range(0, n, batch)]


def _flat(results):
    return [row for rows in results for row in rows]


def run_local(task_list, workers=None):
    workers = min(workers or os.cpu_count() or 1, len(task_list))
    if workers <= 1:
        return _flat(map(run_batch, task_list))
    with ProcessPoolExecutor(max_workers=workers) as ex:
        return _flat(ex.map(run_batch, task_list))


def run_dask(task_list, address=None):
    from dask.distributed import Client, LocalCluster
    if address:
        with Client(address) as client:
            return _flat(client.gather(client.map(run_batch, task_list, pure=False)))
    with LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        return _flat(client.gather(client.map(run_batch, task_list, pure=False)))


HIGHER_IS_BETTER = ("sphere_margin_min",)


def modes_of(rows):
    return [m for m in MODES if any(r["mode"] == m for r in rows)]


def summarise(rows, keys=None):
    """Per mode: runs, failures, failures by reason, and median / 95th percentile / worst of each metric (the
    5th percentile and the least for a metric where higher is better, HIGHER_IS_BETTER)."""
    keys = keys or [f"{d}.rms_steady" for d in DOF_NAMES] + [f"{d}.total_variation_after_transient"
                                                            for d in DOF_NAMES] + [
        "cross_track_rms", "path_error_rms", "sphere_margin_min", "energy_per_km"]
    out = {}
    for mode in modes_of(rows):
        rs = [r for r in rows if r["mode"] == mode]
        missed = {}
        for r in rs:
            for k in r["missed"]:
                missed[k] = missed.get(k, 0) + 1
        s = {"runs": len(rs), "failures": sum(not r["succeeded"] for r in rs),
             "failures_on_odometry": sum(not r.get("measured_succeeded", r["succeeded"]) for r in rs),
             "by_reason": {k: sum(k in r["reasons"] for r in rs) for k in REASONS},
             "by_cause": {k: sum(r.get("cause") == k for r in rs) for k in CAUSES},
             "missed_by_waypoint": dict(sorted(missed.items()))}
        for k in keys:
            v = np.array([r[k] for r in rs], dtype=float)
            v = v[np.isfinite(v)]
            up = k in HIGHER_IS_BETTER       # its bad tail is the low one: "p95" is the 5th percentile, worst the least
            s[k] = ({"median": float(np.median(v)), "p95": float(np.percentile(v, 5 if up else 95)),
                     "worst": float(v.min() if up else v.max())}
                    if v.size else {"median": math.nan, "p95": math.nan, "worst": math.nan})
        out[mode] = s
    return out


def markdown(summary):
    rows = ["| mode | runs | failures | metric | median | 95th percentile | worst |", "|---|---|---|---|---|---|---|"]
    for mode, s in summary.items():
        for k, v in s.items():
            if isinstance(v, dict) and "median" in v:
                rows.append(f"| {mode} | {s['runs']} | {s['failures']} | {k} | {v['median']:.4g} | {v['p95']:.4g} | "
                            f"{v['worst']:.4g} |")
    return "\n".join(rows)


def main(argv=None):
    from . import stats
    ap = argparse.ArgumentParser(prog="campaign", description=__doc__.split("\n\n")[0])
    ap.add_argument("-n", type=int, default=100, help="scenarios per mode")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--modes", nargs="*", default=list(MODES), choices=MODES)
    ap.add_argument("--params-file", default=None, help="the base scenario (default: the paper's disturbed case)")
    ap.add_argument("--dask", nargs="?", const="", default=None, help="run on Dask: a local cluster, or ADDRESS")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--batch", type=int, default=BATCH, help="scenarios stepped together (per process)")
    ap.add_argument("--out", default=None, help="output folder, new or empty (default: a new runs/campaign-<time>)")
    a = ap.parse_args(argv)
    for name, value, lo in (("-n", a.n, 1), ("--batch", a.batch, 1), ("--workers", a.workers, 1)):
        if value is not None and value < lo:
            ap.error(f"{name} {value}: must be at least {lo}")
    if not a.modes:
        ap.error("--modes: name at least one mode")
    ov = None if a.params_file else {"plant_sim": {"disturbance": "paper"}}
    try:
        kernels.scalar_name()
        Scenario.from_params_file(a.params_file, ov)      # the base scenario is valid, before any worker starts
        tl = tasks(a.n, a.seed, a.modes, a.params_file, a.batch, ov)
        # claimed before the runs, atomically: two campaigns into one folder cannot both write it
        out = claim_out_dir(a.out) if a.out else new_run_dir("runs", prefix="campaign-")
    except (ConfigError, kernels.KernelChoiceError, OSError) as exc:
        print(f"campaign: error: {exc}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    rows = run_dask(tl, a.dask or None) if a.dask is not None else run_local(tl, a.workers)
    wall = time.perf_counter() - t0
    summary = summarise(rows)
    ratios = stats.paired_ratios(rows, seed=a.seed)
    text = markdown(summary) + "\n\n" + stats.failure_table(summary) + "\n\n" + stats.ratio_table(ratios)
    (out / "campaign.json").write_text(json.dumps({"rows": rows, "summary": summary, "wall_s": wall}, indent=2))
    (out / "campaign.md").write_text(text + "\n")
    stats.plot(rows, out / "campaign.png", seed=a.seed, ratios=ratios)
    print(text)
    print(f"\n{len(rows)} missions in {wall:.1f} s; {out / 'campaign.md'}, campaign.json, campaign.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
