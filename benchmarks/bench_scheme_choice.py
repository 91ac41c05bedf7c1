"""Which coupling scheme `auto` should pick, for each paper case and tendon: every candidate at the default
macro step against the converged run (0.005 s), over 600 s, with its speed. The table of
docs/coupling.md ("What auto picks").

    python benchmarks/bench_scheme_choice.py [--cases case1,case2] [--tendons beam,spring] [--duration 600]
                                             [--case2-sea seed2|hs2]

Candidates: the motion/force Newton, the force/force ijcsa, and the explicit exchange in the pairing of
smaller loop gain (explicit-jacobi). The converged run is ijcsa at 0.005 s with 3 correctors (the
Newton's loop gain grows as 1/H^2 under a heavy hull with the massless spring, so it is ijcsa that
converges there at a small step; for the beam both agree at 0.005 s). Errors, relative to the
converged run: the RMS of the hull surge's difference over the first 60 s (point by point, where the
runs still follow each other), and the difference of the surge's standard deviation over the whole
run (over hundreds of seconds, runs at the paper's reading do not converge point by point:
docs/coupling.md). One process per (case, tendon); the wall times of one process are comparable.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

# Case 2's seed 1 at Hs 9 m goes slack at 35 s (docs/model-decisions.md): seed 2's sea lasts 600 s with
# the default scheme; Hs 2 m is the dry-top comparison of the paper-case tests
CASE2_SEAS = {"seed2": {"waves": {"seed": 2}}, "hs2": {"waves": {"Hs": 2.0}}}
CANDIDATES = ("newton-motion-force", "ijcsa", "explicit-jacobi")
H, H_REF, EARLY = 0.05, 0.005, 60.0


def _run(case, tendon, scheme, h, T, fmu_dir, tmp, overrides, iterations=None):
    from orchestrator.app.runner import run_scenario
    from orchestrator.app.scenario import load_scenario
    run = {"duration": T, "macro_step": h, "output_interval": 0.1, "coupling": scheme}
    if iterations:
        run["coupling_iterations"] = iterations
    sc = load_scenario(case).with_overrides({**overrides, "tendon": {"model": tendon}, "run": run})
    out = Path(tmp) / f"{case}_{tendon}_{scheme}_{h}"
    t0 = time.perf_counter()
    res = run_scenario(sc, out, fmu_dir=fmu_dir, progress=False, log=lambda *a: None)
    wall = time.perf_counter() - t0
    d = np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)
    dg = res.diagnostics or {}
    iters = dg.get("corrector_iterations", 0) / max(dg.get("macro_steps", 1), 1)
    return d["time_s"], d["hull_surge_m"], res.status, res.end_time, wall, dg.get("coupling_scheme", scheme), iters


def one(case, tendon, T, fmu_dir, case2_sea="seed2"):
    sea = CASE2_SEAS[case2_sea] if case == "case2" else {}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tr, yr, st, end, wall_ref, _, _ = _run(case, tendon, "ijcsa", H_REF, T, fmu_dir, tmp, sea, iterations=3)
        if st != "completed":
            return [(case, tendon, "converged run", f"stopped at {end:g} s", None, None, None, None)]
        k = int(round(EARLY / 0.1))
        for scheme in CANDIDATES:
            t, y, st, end, wall, name, iters = _run(case, tendon, scheme, H, T, fmu_dir, tmp, sea)
            if st != "completed":
                rows.append((case, tendon, name, f"stopped at {end:g} s", None, None, wall, iters))
                continue
            n = min(len(y), len(yr))
            early = float(np.sqrt(np.mean((y[1:k + 1] - yr[1:k + 1]) ** 2)) / np.sqrt(np.mean(yr[1:k + 1] ** 2)))
            std = float(np.std(y[:n]) / np.std(yr[:n]) - 1)
            rows.append((case, tendon, name, "completed", early, std, wall, iters))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="case1,case2")
    ap.add_argument("--tendons", default="beam,spring")
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--case2-sea", choices=tuple(CASE2_SEAS), default="seed2",
                    help="Case 2's sea: Hs 9 m in seed 2's phases, or Hs 2 m (default: %(default)s)")
    a = ap.parse_args()
    from orchestrator.app.build import BuildConfig
    from orchestrator.app.runner import ensure_fmus
    fmu_dir = ensure_fmus(BuildConfig(), log=lambda *x: None)
    jobs = [(c, t) for c in a.cases.split(",") for t in a.tendons.split(",")]
    with ProcessPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(one, *zip(*jobs), [a.duration] * len(jobs), [fmu_dir] * len(jobs),
                                [a.case2_sea] * len(jobs)))
    print(f"\nCase 2's sea: {CASE2_SEAS[a.case2_sea]}; {a.duration:g} s at H = {H} s against ijcsa at {H_REF} s; surge errors relative to the converged run")
    print(f"{'case':6s} {'tendon':7s} {'scheme':34s} {'status':18s} {'RMS 0-60 s':>11s} {'std, all':>9s} {'wall s':>7s} "
          f"{'correctors':>10s}")
    for rows in results:
        for case, tendon, name, st, early, std, wall, iters in rows:
            e = f"{100 * early:10.2f}%" if early is not None else f"{'-':>11s}"
            s = f"{100 * std:+8.2f}%" if std is not None else f"{'-':>9s}"
            w = f"{wall:7.1f}" if wall is not None else f"{'-':>7s}"
            c = f"{iters:10.2f}" if iters is not None else f"{'-':>10s}"
            print(f"{case:6s} {tendon:7s} {name:34s} {st:18s} {e} {s} {w} {c}")


if __name__ == "__main__":
    main()
