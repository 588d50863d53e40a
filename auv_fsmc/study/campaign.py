"""Robustness campaigns: N scenarios drawn from distributions, run through the core's batch
engine, the metrics' distribution per controller mode.

Each scenario is a list of parameter overrides drawn from its own seed, and the vehicles of a
batch do not influence each other, so a scenario's result depends on nothing but (campaign
seed, index, mode): however the scenarios are cut into batches, and whether the batches run
in the local process pool or on Dask (`dask.distributed`, the `dask` extra: a local cluster,
or a scheduler address to scale out), the results are identical.
"""
import argparse
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from ..core.batch import simulate_batch
from ..core.failures import failure_reasons, succeeded
from ..core.metrics import DOF_NAMES
from ..core.scenario import Scenario

MODES = ("smc_sign", "smc_tanh", "fsmc")
BATCH = 500   # scenarios stepped together per process (logs: about 0.1 GB per 1,000 vehicles)
PAPER_AMPL = (3.0, 0.0, 10.0, 0.0, 0.0, 0.2)


def draw(campaign_seed, index):
    """The overrides of scenario `index`: disturbance amplitude and phase, current, model
    mismatch, initial offsets, odometry noise, and the plant's own seed."""
    rng = np.random.default_rng([campaign_seed, index])
    scale = rng.uniform(0.5, 1.5)
    cur = rng.normal(0.0, 0.1, 2)
    return {
        "plant_sim": {
            "disturbance": "paper",
            "disturbance_amplitude": [a * scale for a in PAPER_AMPL],
            "disturbance_phase": float(rng.uniform(-math.pi, math.pi)),
            "current_ned": [float(cur[0]), float(cur[1]), 0.0],
            "current_mu": 0.05, "current_sigma": float(rng.uniform(0.0, 0.05)),
            "initial_position_ned": [float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(rng.uniform(0, 0.5))],
            "initial_euler": [0.0, 0.0, float(rng.uniform(-0.3, 0.3))],
            "noise_position": float(rng.uniform(0.0, 0.02)), "noise_angle": float(rng.uniform(0.0, 0.005)),
            "seed": int(rng.integers(0, 2**31 - 1)),
        },
        "fsmc_controller": {
            "estimate_scale.inertia": float(rng.uniform(0.7, 1.3)),
            "estimate_scale.damping": float(rng.uniform(0.7, 1.3)),
            "estimate_scale.coriolis": float(rng.uniform(0.7, 1.3)),
        },
    }


def _row(index, mode, m):
    row = {"index": index, "mode": mode, "complete": m["complete"], "outcome": m["outcome"],
           "circling": m["circling"], "succeeded": succeeded(m), "duration": m["duration"],
           "cross_track_rms": m["cross_track_rms"]}
    for d in DOF_NAMES:
        for k in ("rms_after_transient", "total_variation", "effort_int_tau2", "max_abs"):
            row[f"{d}.{k}"] = m[d][k]
    return row


def scenario(params_file, seed, index, mode, guidance=()):
    """Scenario `index` of a campaign; guidance: los_guidance overrides for all, as (name, value) pairs."""
    ov = draw(seed, index)
    ov["fsmc_controller"]["mode"] = mode
    ov["los_guidance"] = dict(guidance)
    return Scenario.from_params_file(params_file, ov)


def run_batch(task):
    """(params_file, campaign_seed, indices, mode, guidance) -> one flat dict of metrics per
    scenario, all scenarios stepped together by the batch engine."""
    params_file, seed, indices, mode, guidance = task
    res = simulate_batch([scenario(params_file, seed, i, mode, guidance) for i in indices])
    return [_row(i, mode, res.metrics(j)) for j, i in enumerate(indices)]


def tasks(n, seed=1, modes=MODES, params_file=None, batch=BATCH, guidance=None):
    """The campaign cut into batches of at most `batch` scenarios, per mode (guidance: los_guidance
    overrides for every scenario)."""
    g = tuple(sorted((guidance or {}).items()))
    return [(params_file, seed, tuple(range(i, min(i + batch, n))), mode, g)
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


def summarise(rows, keys=None):
    """Per mode and metric: median, 95th percentile, worst; and the failure count."""
    keys = keys or [f"{d}.rms_after_transient" for d in DOF_NAMES] + [f"{d}.total_variation" for d in DOF_NAMES] + \
        ["cross_track_rms"]
    out = {}
    for mode in sorted({r["mode"] for r in rows}, key=lambda m: MODES.index(m) if m in MODES else 9):
        rs = [r for r in rows if r["mode"] == mode]
        s = {"runs": len(rs), "failures": sum(not r["succeeded"] for r in rs)}
        for k in keys:
            v = np.array([r[k] for r in rs])
            s[k] = {"median": float(np.median(v)), "p95": float(np.percentile(v, 95)), "worst": float(v.max())}
        out[mode] = s
    return out


def markdown(summary):
    rows = ["| mode | runs | failures | metric | median | 95th percentile | worst |", "|---|---|---|---|---|---|---|"]
    for mode, s in summary.items():
        for k, v in s.items():
            if isinstance(v, dict):
                rows.append(f"| {mode} | {s['runs']} | {s['failures']} | {k} | {v['median']:.4g} | {v['p95']:.4g} | "
                            f"{v['worst']:.4g} |")
    return "\n".join(rows)


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    modes = [m for m in MODES if any(r["mode"] == m for r in rows)]
    fig, axs = plt.subplots(1, 3, figsize=(11, 3.6))
    for ax, d in zip(axs, DOF_NAMES):
        data = [[r[f"{d}.rms_after_transient"] for r in rows if r["mode"] == m] for m in modes]
        ax.boxplot(data, tick_labels=modes, showfliers=True)
        ax.set_yscale("log")
        ax.set_title(f"{d}: RMS error after transient")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="campaign", description=__doc__.split("\n\n")[0])
    ap.add_argument("-n", type=int, default=100, help="scenarios per mode")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--modes", nargs="*", default=list(MODES), choices=MODES)
    ap.add_argument("--params-file", default=None)
    ap.add_argument("--dask", nargs="?", const="", default=None, help="run on Dask: a local cluster, or ADDRESS")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--batch", type=int, default=BATCH, help="scenarios stepped together (per process)")
    ap.add_argument("--out", default="runs/campaign")
    a = ap.parse_args(argv)
    tl = tasks(a.n, a.seed, a.modes, a.params_file, a.batch)
    t0 = time.perf_counter()
    rows = run_dask(tl, a.dask or None) if a.dask is not None else run_local(tl, a.workers)
    wall = time.perf_counter() - t0
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    summary = summarise(rows)
    (out / "campaign.json").write_text(json.dumps({"rows": rows, "summary": summary, "wall_s": wall}, indent=2))
    (out / "campaign.md").write_text(markdown(summary) + "\n")
    plot(rows, out / "campaign.png")
    print(markdown(summary))
    print(f"\n{len(rows)} missions in {wall:.1f} s; {out / 'campaign.md'}, campaign.json, campaign.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
