"""Paired comparisons of campaign rows: per-scenario ratios between modes with bootstrap 95 %
confidence intervals of their median, failures by reason, and the figure.

Every mode flies the same scenarios (same index, same draw), so a comparison is made scenario
by scenario: ratio_i = metric(mode, i) / metric(reference, i), over the scenarios that both
modes flew successfully (a failed run's tracking figures describe a failure, which the failure
counts report). The median of the ratios gets a percentile bootstrap CI (scipy.stats.bootstrap,
seeded). The verdict, for the reference's metric: "lower" when the whole CI lies above 1 and the
median ratio is at least 1.1 (a difference an engineer would act on), "higher" when the whole CI
lies below 1 and the median is at most 1/1.1, "within 10 %" when the CI excludes 1 but the median
is within that band, "not resolved" when the CI contains 1, and "too few pairs" below 10 pairs or
below half the draws (selection: the draws both modes survived are not the campaign). Beside
the ratios, every draw counts in the success rates (Wilson 95 % intervals) and the failures by
cause.
"""
import math

import numpy as np
from scipy.stats import bootstrap

from ..core.failures import REASONS
from ..core.metrics import DOF_NAMES

REFERENCE = "fsmc"
RATIO_METRICS = tuple(f"{d}.rms_steady" for d in DOF_NAMES) + tuple(
    f"{d}.effort_after_transient" for d in DOF_NAMES) + tuple(f"{d}.total_variation_after_transient" for d in DOF_NAMES)
LABELS = {"rms_steady": "steady RMS", "effort_after_transient": "∫τ²dt after transient",
          "total_variation_after_transient": "TV after transient"}
N_RESAMPLES = 2000
MIN_PAIRS = 10          # fewer successful pairs than this: no verdict
MIN_SHARE = 0.5         # nor when the pairs are fewer than this share of the draws (a ratio over the few draws
                        # both modes survived describes those draws, not the campaign)
MATERIAL = 1.1          # a ratio within [1/1.1, 1.1] is "within 10 %"


def median_ci(values, seed=0, confidence=0.95):
    """(median, low, high): the percentile bootstrap CI of the median of `values`."""
    v = np.asarray(values, dtype=float)
    med = float(np.median(v))
    if v.size < 2 or np.all(v == v[0]):
        return med, med, med
    res = bootstrap((v,), np.median, confidence_level=confidence, n_resamples=N_RESAMPLES, method="percentile",
                    random_state=np.random.default_rng(seed), vectorized=True, axis=-1)
    return med, float(res.confidence_interval.low), float(res.confidence_interval.high)


def verdict(median, lo, hi, n, draws=None):
    """The reference's metric against the other mode's, from the median ratio other/reference and its CI over
    n pairs of `draws` (None: not weighed)."""
    if n < MIN_PAIRS or (draws is not None and n < MIN_SHARE * draws):
        return "too few pairs"
    if lo > 1.0:
        return "lower" if median >= MATERIAL else "within 10 %"
    if hi < 1.0:
        return "higher" if median <= 1.0 / MATERIAL else "within 10 %"
    return "not resolved"


def paired_ratios(rows, reference=REFERENCE, metrics=RATIO_METRICS, seed=0):
    """[{mode, metric, n, median, lo, hi, verdict}] of metric(mode) / metric(reference), paired by
    scenario index over the scenarios both flew successfully."""
    by = {}
    for r in rows:
        by.setdefault(r["mode"], {})[r["index"]] = r
    ref = by.get(reference, {})
    draws = len(ref)
    out = []
    for mode in [m for m in by if m != reference]:
        both = sorted(i for i in by[mode] if i in ref and by[mode][i]["succeeded"] and ref[i]["succeeded"])
        for k in metrics:
            num = np.array([by[mode][i][k] for i in both], dtype=float)
            den = np.array([ref[i][k] for i in both], dtype=float)
            ok = np.isfinite(num) & np.isfinite(den) & (den > 0.0)
            ratios = num[ok] / den[ok]
            if ratios.size == 0:
                out.append({"mode": mode, "metric": k, "n": 0, "draws": draws, "median": math.nan, "lo": math.nan,
                            "hi": math.nan, "verdict": "too few pairs"})
                continue
            med, lo, hi = median_ci(ratios, seed)
            out.append({"mode": mode, "metric": k, "n": int(ratios.size), "draws": draws, "median": med, "lo": lo,
                        "hi": hi, "verdict": verdict(med, lo, hi, ratios.size, draws)})
    return out


def label(metric):
    dof, k = metric.split(".", 1)
    return f"{LABELS.get(k, k)} {dof}"


def ratio_table(ratios, reference=REFERENCE):
    rows = [f"| mode / {reference} | metric | pairs of draws | median ratio | 95 % CI | {reference}'s is |",
            "|---|---|---|---|---|---|"]
    for r in ratios:
        rows.append(f"| {r['mode']} | {label(r['metric'])} | {r['n']} of {r['draws']} | {r['median']:.3g} | "
                    f"{r['lo']:.3g} – {r['hi']:.3g} | {r['verdict']} |")
    return "\n".join(rows)


def success_ci(k, n, confidence=0.95):
    """The success rate k/n and its Wilson score interval (scipy.stats.binomtest): (rate, lo, hi)."""
    from scipy.stats import binomtest
    ci = binomtest(k, n).proportion_ci(confidence_level=confidence, method="wilson")
    return k / n, float(ci.low), float(ci.high)


def failure_table(summary):
    """Per mode over every draw: the success rate with its 95 % Wilson interval (judged on the true state),
    the failures a judgement on the odometry would have counted, the failures by cause (guidance: only
    waypoints the reference itself misses; navigation: only those and waypoints the odometry said were
    reached; control: the rest) and by reason (a run may fail for several reasons)."""
    used = [k for k in REASONS if any(s["by_reason"][k] for s in summary.values())]
    rows = ["| mode | runs | succeeded (95 % CI) | failed | failed on the odometry | by guidance | by navigation | "
            "by control | " + " | ".join(used) + " |", "|---|---|---|---|---|---|---|---|" + "---|" * len(used)]
    for mode, s in summary.items():
        n, f = s["runs"], s["failures"]
        rate, lo, hi = success_ci(n - f, n)
        bc = s.get("by_cause", {})
        rows.append(f"| {mode} | {n} | {rate:.1%} ({lo:.1%} – {hi:.1%}) | {f} | {s.get('failures_on_odometry', f)} | "
                    f"{bc.get('guidance', 0)} | {bc.get('navigation', 0)} | {bc.get('control', 0)} | "
                    + " | ".join(str(s["by_reason"][k]) for k in used) + " |")
    return "\n".join(rows)


def plot(rows, path, reference=REFERENCE, seed=0, title=None, ratios=None):
    """Per mode against the reference: the per-scenario steady-RMS ratios per DOF (log scale, the
    median's 95 % CI marked; ratios: paired_ratios of these rows, if already computed), and the
    failures by reason."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    if ratios is None:
        ratios = paired_ratios(rows, reference, tuple(f"{d}.rms_steady" for d in DOF_NAMES), seed)
    modes = [m for m in dict.fromkeys(r["mode"] for r in rows) if m != reference]
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.2))
    ax = axs[0]
    by = {}
    for r in rows:
        by.setdefault(r["mode"], {})[r["index"]] = r
    pos, ticks = 0, []
    for mode in modes:
        for d in DOF_NAMES:
            k = f"{d}.rms_steady"
            both = [i for i in by[mode] if i in by.get(reference, {}) and by[mode][i]["succeeded"]
                    and by[reference][i]["succeeded"] and by[reference][i][k] > 0]
            v = [by[mode][i][k] / by[reference][i][k] for i in both]
            if v:
                ax.boxplot([v], positions=[pos], widths=0.6, showfliers=False)
                ci = next(r for r in ratios if r["mode"] == mode and r["metric"] == k)
                ax.plot([pos, pos], [ci["lo"], ci["hi"]], color="C3", lw=3)
            ticks.append((pos, f"{mode}\n{d}"))
            pos += 1
        pos += 0.5
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_yscale("log")
    ax.set_xticks([p for p, _ in ticks], [t for _, t in ticks], fontsize=7)
    ax.set_ylabel(f"steady RMS, mode / {reference} (per scenario)")
    ax.set_title("paired ratios (box: quartiles; red: 95 % CI of the median)")
    ax.grid(alpha=0.3, which="both")
    ax = axs[1]
    all_modes = list(dict.fromkeys(r["mode"] for r in rows))
    used = [k for k in REASONS if any(k in r["reasons"] for r in rows)]
    x = np.arange(len(all_modes))
    w = 0.8 / max(len(used), 1)
    ax.bar(x, [sum(not r["succeeded"] for r in rows if r["mode"] == m) for m in all_modes], w, color="k",
           label="failed (any reason)")
    for j, k in enumerate(used):
        ax.bar(x + (j + 1) * w, [sum(k in r["reasons"] for r in rows if r["mode"] == m) for m in all_modes], w,
               label=k)
    ax.set_xticks(x + len(used) * w / 2, all_modes)
    ax.set_ylabel("runs")
    ax.set_title("failures by reason")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, axis="y")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
