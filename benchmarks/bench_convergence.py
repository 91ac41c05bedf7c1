"""The co-simulation against the monolithic reference, at the default settings: the tables of
docs/coupling.md.

    python benchmarks/bench_convergence.py [--cases case1,case2]

For each case (Case 1 at Hs 9 m, Case 2 at Hs 2 m, where its hull lasts): the relative RMS error of
hull surge (and of pitch about its mean) over 60 s at H = 0.1, 0.05 and 0.025 s (hull substep H/5,
tendon H) against the monolithic reference Richardson-extrapolated from 0.005 and 0.0025 s, with the
observed order; and over 600 s at the default H = 0.05 s against the reference at 0.005 s. One process
per case. The same quantities are asserted by the slow tests of tests/test_orchestrator.py.
"""
from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

SEAS = {"case1": 9.0, "case2": 2.0}


def reference(case, Hs, T, dt):
    from orchestrator.app.scenario import load_scenario
    from orchestrator.reference.monolithic import MonolithicTLP
    sc = load_scenario(case).with_overrides({"waves": {"Hs": Hs}, "run": {"duration": T}})
    m = MonolithicTLP.from_scenario(sc, dt=dt)
    every = int(round(0.1 / dt))
    out = []
    for k in range(int(round(T / dt))):
        m.step()
        if (k + 1) % every == 0:
            o = m.sample()
            out.append((o.hinge_y, o.pitch))
    return np.array(out)


def cosim(case, Hs, T, H, fmu_dir, tmp):
    from orchestrator.app.runner import run_scenario
    from orchestrator.app.scenario import load_scenario
    sc = load_scenario(case).with_overrides({"waves": {"Hs": Hs}, "hull": {"max_substep": H / 5},
                                             "tendon": {"max_substep": H},
                                             "run": {"duration": T, "macro_step": H, "output_interval": 0.1}})
    out = Path(tmp) / f"{case}_{H}_{T}"
    res = run_scenario(sc, out, fmu_dir=fmu_dir, progress=False, log=lambda *a: None)
    if res.status != "completed":
        raise RuntimeError(f"{case} H = {H}: {res.message}")
    d = np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)
    return np.column_stack([d["hull_surge_m"][1:], d["hull_pitch_rad"][1:]]), res


def rel(a, ref, about_mean=False):
    n = min(len(a), len(ref))
    a, ref = a[:n], ref[:n]
    if about_mean:
        m = ref.mean()
        a, ref = a - m, ref - m
    return float(np.sqrt(np.mean((a - ref) ** 2)) / np.sqrt(np.mean(ref ** 2)))


def measure(case, fmu_dir):
    Hs = SEAS[case]
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        r1, r2 = reference(case, Hs, 60.0, 0.005), reference(case, Hs, 60.0, 0.0025)
        rich = (4 * r2 - r1) / 3
        rows = []
        for H in (0.1, 0.05, 0.025):
            y, res = cosim(case, Hs, 60.0, H, fmu_dir, tmp)
            rows.append((H, rel(y[:, 0], rich[:, 0]), rel(y[:, 1], rich[:, 1], True),
                         res.diagnostics["corrector_iterations"] / res.diagnostics["macro_steps"]))
        ref600 = reference(case, Hs, 600.0, 0.005)
        y600, res600 = cosim(case, Hs, 600.0, 0.05, fmu_dir, tmp)
        # the default hull substep is 0.01 s = H/5: the 600 s run is the default run
        long = (rel(y600[:, 0], ref600[:, 0]), rel(y600[:, 1], ref600[:, 1], True), res600.diagnostics["coupling_scheme"])
    return case, Hs, rows, long, time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="case1,case2")
    a = ap.parse_args(argv)
    from orchestrator.app.build import BuildConfig
    from orchestrator.app.runner import ensure_fmus
    fmu_dir = ensure_fmus(BuildConfig(), log=lambda *x: None)
    cases = a.cases.split(",")
    with ProcessPoolExecutor(len(cases)) as ex:
        results = list(ex.map(measure, cases, [fmu_dir] * len(cases)))
    for case, Hs, rows, long, wall in results:
        print(f"\n{case}, Hs {Hs:g} m ({wall:.0f} s wall)")
        print("| H [s] | surge error | pitch error | correctors per step |")
        print("|---:|---:|---:|---:|")
        for H, es, ep, it in rows:
            print(f"| {H:g} | {100 * es:.3f} % | {100 * ep:.3f} % | {it:.2f} |")
        order_s = math.log(rows[0][1] / rows[2][1]) / math.log(4)
        order_p = math.log(rows[0][2] / rows[2][2]) / math.log(4)
        print(f"observed order 0.1 -> 0.025 s: surge {order_s:.2f}, pitch {order_p:.2f}")
        print(f"600 s at H = 0.05 s ({long[2]}): surge {100 * long[0]:.3f} %, pitch {100 * long[1]:.3f} % "
              "against the reference at 0.005 s")


if __name__ == "__main__":
    main()
