"""Do short runs predict the extremes of long ones? An ensemble of short realisations predicts the
3-hour most probable maximum (and least tension) by each method of ``ensemble_statistics``; 3-hour
runs of the same model on other seeds give the maxima it should predict.

Run:  python benchmarks/bench_extremes_validation.py [--case case1] [--short 20] [--short-duration 600]
                                                     [--long 10] [--out results/extremes_validation]

Prints, per extreme and method, the short ensemble's 3-hour MPM with its 95 % interval, and the
reference from the long runs: the Gumbel fit of their 3-hour maxima (no extrapolation), their
median and range, and the share of them below each MPM (for a Gumbel-distributed maximum, the MPM
is exceeded with probability 1 - 1/e = 0.63). Writes a figure (``--figure``). The runs are kept in
``--out``: a rerun only analyses them again.
"""
import argparse
import json
import math
from pathlib import Path

import numpy as np

from orchestrator.analysis.extremes import mpm_interval
from orchestrator.app.scenario import load_scenario
from orchestrator.campaigns.ensemble import EXTREMES, expand, run_ensemble
from orchestrator.analysis.extreme_estimates import METHODS

D = 10800.0


def rows_of(out: Path):
    return [json.loads(p.read_text()) for p in sorted((out / "runs").glob("*/summary.json"))]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default="case1")
    ap.add_argument("--short", type=int, default=20)
    ap.add_argument("--short-duration", type=float, default=600.0)
    ap.add_argument("--long", type=int, default=10)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="results/extremes_validation")
    ap.add_argument("--long-cut", type=float, default=None,
                    help="the long runs' start-up cut [s] (default: the short ensemble's; give the one the long runs "
                         "were made with to analyse them again)")
    ap.add_argument("--figure", default="docs/figures/extremes_validation.png")
    a = ap.parse_args()
    out = Path(a.out)
    base = load_scenario(a.case)
    short = run_ensemble(expand(base.with_overrides({"run": {"duration": a.short_duration}}),
                                list(range(1, a.short + 1))), out / "short", workers=a.workers, mpm_durations=(D,))
    cut = short["transient_s"] if a.long_cut is None else a.long_cut
    longs = run_ensemble(expand(base.with_overrides({"run": {"duration": D + cut}}),
                                list(range(1001, 1001 + a.long))), out / "long", workers=a.workers,
                         transient=cut, mpm_durations=(D,))
    import pandas as pd
    st = pd.read_csv(out / "short" / "ensemble_statistics.csv").iloc[0]
    long_rows = [r for r in rows_of(out / "long") if r["status"] == "completed"]
    print(f"{a.case}: {short['completed']} runs of {a.short_duration:g} s (transient cut {cut:g} s, blocks of "
          f"{short['block_s']:g} s) predict the 3-hour extremes; {len(long_rows)} runs of {D:g} s (after the same cut) "
          f"on other seeds give them; {short['wall_time_s'] + longs['wall_time_s']:.0f} s wall")
    table = []
    for name, _col, sign, unit in EXTREMES:
        obs = np.array([sign * r["extremes"][name]["maximum"] for r in long_rows])
        ref = mpm_interval(sign * obs, 1.0)
        ref_v = (sign * ref["mpm"], *sorted((sign * ref["ci_lo"], sign * ref["ci_hi"])))
        scale = 1e6 if unit == "N" else 1.0
        u = "MN" if unit == "N" else unit
        print(f"\n{name} [{u}]: 3-hour extremes of the long runs: median {np.median(obs) / scale:.2f}, "
              f"range {obs.min() / scale:.2f} to {obs.max() / scale:.2f}; their Gumbel mode "
              f"{ref_v[0] / scale:.2f} [{ref_v[1] / scale:.2f}, {ref_v[2] / scale:.2f}]")
        print(f"  {'method':8s} {'3-h MPM':>9s} {'95 % interval':>20s}  {'long extremes beyond':>20s}  flag")
        k = f"{name}_lead_mpm_{D:g}s"
        v, lo, hi = st[f"{k}_{unit}"], st[f"{k}_ci_lo_{unit}"], st[f"{k}_ci_hi_{unit}"]
        method = st.get(f"{k}_method")
        inside = bool(lo <= ref_v[0] <= hi) if math.isfinite(v) else False
        print(f"  the summary leads with {method if isinstance(method, str) else 'no method'}: {v / scale:.2f} "
              f"[{lo / scale:.2f}, {hi / scale:.2f}]; the long runs' Gumbel mode is "
              f"{'inside' if inside else 'OUTSIDE'} its interval")
        for m in METHODS:
            k = f"{name}_{m}_mpm_{D:g}s"
            v, lo, hi = st[f"{k}_{unit}"], st[f"{k}_ci_lo_{unit}"], st[f"{k}_ci_hi_{unit}"]
            beyond = np.mean(sign * obs > sign * v) if math.isfinite(v) else math.nan
            flag = st.get(f"{k}_flag")
            flag = "" if not isinstance(flag, str) else flag
            print(f"  {m:8s} {v / scale:9.2f} [{lo / scale:8.2f}, {hi / scale:8.2f}]  {beyond:20.2f}  {flag}")
            table.append((name, u, m, v / scale, lo / scale, hi / scale, beyond, ref_v[0] / scale,
                          ref_v[1] / scale, ref_v[2] / scale, obs / scale))
    start_up(out / "long", long_rows)
    if a.figure:
        plot(table, Path(a.figure), a)


def start_up(out: Path, long_rows):
    """The surge's and the tension's variance across the long runs in successive windows: whether the
    start-up outlasts the short runs' half (docs/ensembles.md, the start-up transient)."""
    runs = [np.genfromtxt(out / "runs" / p.name / "timeseries.csv", delimiter=",", names=True)
            for p in sorted((out / "runs").iterdir()) if (p / "summary.json").is_file()
            and json.loads((p / "summary.json").read_text())["status"] == "completed"]
    if not runs:
        return
    n = min(r.size for r in runs)
    t = runs[0]["time_s"][:n]
    edges = [0.0, 150.0, 300.0, 600.0, 1200.0, 3600.0, float(t[-1])]
    print(f"\nthe long runs' variance across {len(runs)} seeds (about each seed's mean after 1200 s), by window:")
    for col, scale, unit in (("hull_surge_m", 1.0, "m^2"), ("top_tension_N", 1e12, "MN^2")):
        x = np.vstack([r[col][:n] for r in runs])
        dev = x - x[:, t >= 1200.0].mean(axis=1, keepdims=True)
        parts = [f"{a:g}-{b:g} s: {np.mean(dev[:, (t >= a) & (t < b)] ** 2) / scale:.4g}" for a, b in zip(edges, edges[1:])]
        print(f"  {col} [{unit}]: " + ", ".join(parts))


def plot(table, path: Path, a):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = list(dict.fromkeys(t[0] for t in table))
    fig, axes = plt.subplots(1, len(names), figsize=(4.4 * len(names), 3.6))
    for ax, name in zip(np.atleast_1d(axes), names):
        rows = [t for t in table if t[0] == name]
        obs = rows[0][10]
        ax.axvspan(rows[0][8], rows[0][9], color="0.85", label="Gumbel mode of the long runs' extremes, 95 %")
        ax.plot(obs, np.full(obs.size, -1), "k|", ms=12, label=f"{obs.size} long runs' 3-h extremes")
        for i, t in enumerate(rows):
            ax.errorbar(t[3], i, xerr=[[t[3] - t[4]], [t[5] - t[3]]], fmt="o", capsize=3)
        ax.set_yticks(range(-1, len(rows)), ["3-h runs"] + [t[2] for t in rows])
        ax.set_xlabel(f"{name.replace('_', ' ')}, 3 hours [{rows[0][1]}]")
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize=7, loc="upper right")
    fig.suptitle(f"{a.case}: {a.short} runs of {a.short_duration:g} s predict the 3-hour extremes "
                 f"(95 % intervals)", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    print(f"\nfigure: {path}")


if __name__ == "__main__":
    main()
