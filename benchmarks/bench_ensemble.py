"""Ensemble throughput on a local Dask cluster: the same realisations with 1 and with 2 workers.

Run:  python benchmarks/bench_ensemble.py [--runs 8] [--duration 60] [--case case1]

Prints realisations per minute and simulated seconds per wall second for each worker count, and the
speed-up of 2 workers over 1 measured in the same run.
"""
import argparse
import tempfile
import time
from pathlib import Path

from orchestrator.app import build as _build
from orchestrator.campaigns.ensemble import expand, run_ensemble
from orchestrator.app.runner import ensure_fmus
from orchestrator.app.scenario import load_scenario


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=8)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--case", default="case1")
    a = ap.parse_args()
    base = load_scenario(a.case).with_overrides({"run": {"duration": a.duration}})
    fmu_dir = ensure_fmus(_build.BuildConfig())
    reals = expand(base, list(range(1, a.runs + 1)))
    walls = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            info = run_ensemble(reals, Path(tmp), workers=workers, transient=min(10.0, a.duration / 2),
                                fmu_dir=fmu_dir, log=lambda *_: None)
            walls[workers] = time.perf_counter() - t0
        print(f"{workers} worker(s): {a.runs} realisations of {a.duration:g} s ({a.case}) in {walls[workers]:.1f} s: "
              f"{60 * a.runs / walls[workers]:.2f} realisations/min, "
              f"{a.runs * a.duration / walls[workers]:.1f} simulated s per wall s ({info['completed']} completed)")
    print(f"speed-up of 2 workers over 1: {walls[1] / walls[2]:.2f}")


if __name__ == "__main__":
    main()
