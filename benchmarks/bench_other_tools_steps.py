"""The paper's cases in a generic FMI master at several fixed steps: the table of docs/other-tools.md.

    python benchmarks/bench_other_tools_steps.py [--duration 600] [--steps 0.01,0.05,0.1,0.2]
                                                 [--cases case1-beam,case1-spring,case2-beam,case2-spring]

For each case and tendon model (Case 1 at Hs 9 m, Case 2 at Hs 2 m, where its hull lasts): the SSP that
``tlp-cosim export-ssp`` writes at each step, run in libcosim (``CosimExecution.from_ssp_file``, its
fixed-step algorithm) for the whole duration, or until an FMU refuses a step; the relative RMS error of
the hull surge against our master's default run of the same scenario (its default step, 0.005 s for the
spring under Case 1, where its force/force scheme is itself 5 % off at 0.05 s). Then the other pairing
(hull-motion, forced with our master's ``--coupling explicit-jacobi-hull-motion``, the same exchange
libcosim runs on that pairing's SSP): when it stops. One process per case. The pairing each SSP gets and
both loop gains are printed with it.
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

SEAS = {"case1": 9.0, "case2": 2.0}
REFERENCE_STEP = {"case1-spring": 0.005}


def scenario(label: str, T: float):
    from orchestrator.app.scenario import load_scenario
    case, tendon = label.split("-")
    return load_scenario(case).with_overrides({"waves": {"Hs": SEAS[case]}, "tendon": {"model": tendon},
                                               "run": {"duration": T}})


def ours(sc, H: float, fmu_dir, out: Path, coupling: str | None = None):
    """Our master at step H: (hull surge at every 0.2 s from 0.2 s, status, end time)."""
    from orchestrator.app.runner import run_scenario
    run = {"macro_step": H, "output_interval": max(H, 0.2)}
    if coupling:       # the exchange libcosim runs, unstable where its gain exceeds one: that is the study
        run["coupling"] = coupling
        run["allow_unstable_coupling"] = True
    res = run_scenario(sc.with_overrides({"run": run}), out, fmu_dir=fmu_dir, progress=False, log=lambda *a: None)
    d = np.atleast_1d(np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True))
    return d["hull_surge_m"][1:], res.status, res.end_time


def libcosim(ssp: Path, H: float, T: float):
    """libcosim's fixed-step run of the SSP: (hull surge every 0.2 s from 0.2 s, steps completed, wall s)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(H * 1e9)))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    idx = ex.slave_index_from_instance_name("hull")
    vr = next(v.reference for v in ex.slave_variables(idx) if v.name.decode() == "hinge_y")
    every = max(1, int(round(0.2 / H)))
    out, done, t0 = [], 0, time.perf_counter()
    for k in range(int(round(T / H))):
        if not ex.step(1):
            break
        done = k + 1
        if done % every == 0:
            out.append(obs.last_real_values(idx, [vr])[0])
    return np.array(out), done, time.perf_counter() - t0


def rel_rms(a, ref):
    n = min(len(a), len(ref))
    return float(np.sqrt(np.mean((a[:n] - ref[:n]) ** 2)) / np.sqrt(np.mean(ref[:n] ** 2)))


def one_case(label: str, steps, T: float, fmu_dir: str) -> list[str]:
    from orchestrator.export.ssp import export_ssp
    sc = scenario(label, T)
    lines = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        h_ref = REFERENCE_STEP.get(label, 0.05)
        ref, status, _ = ours(sc, h_ref, fmu_dir, tmp / "ref")
        assert status == "completed", f"{label}: our master's reference run {status}"
        for H in steps:
            notes = []
            ssp = export_ssp(sc, tmp / f"{label}_{H}.ssp", fmu_dir, step=H, log=notes.append)
            surge, done, wall = libcosim(ssp, H, T)
            n_total = int(round(T / H))
            state = f"{T:g} s" if done == n_total else f"stops at {done * H:.2f} s"
            err = f"{100 * rel_rms(surge, ref):.2f} %" if done == n_total else "-"
            lines.append(f"| {label} | {H:g} | libcosim, {notes[0].split(' (')[0]} | {state} | {err} | "
                         f"{wall:.0f} s | {notes[0].split('(', 1)[1].rstrip(')')} |")
        for H in (0.005, 0.05):
            surge, status, end = ours(sc, H, fmu_dir, tmp / f"hm_{H}", coupling="explicit-jacobi-hull-motion")
            state = f"{T:g} s" if status == "completed" else f"stops at {end:.2f} s"
            lines.append(f"| {label} | {H:g} | explicit-jacobi-hull-motion (ours = libcosim's exchange) | "
                         f"{state} | - | - | - |")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--steps", default="0.01,0.05,0.1,0.2")
    ap.add_argument("--cases", default="case1-beam,case1-spring,case2-beam,case2-spring")
    ap.add_argument("--fmu-dir", help="built FMUs (default: build them into a temporary folder)")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    steps = [float(s) for s in args.steps.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        fmu_dir = args.fmu_dir
        if fmu_dir is None:
            from orchestrator.app.build import BuildConfig, build_all
            build_all(Path(tmp), BuildConfig(), log=lambda *a: None)
            fmu_dir = tmp
        t0 = time.perf_counter()
        with ProcessPoolExecutor(args.workers) as pool:
            results = list(pool.map(one_case, args.cases.split(","), [steps] * 9, [args.duration] * 9,
                                    [str(fmu_dir)] * 9))
    print("| case | step [s] | master, pairing | runs | surge vs our master (RMS) | libcosim wall | loop gains |")
    print("|---|---:|---|---|---:|---:|---|")
    for lines in results:
        print("\n".join(lines))
    print(f"\n{time.perf_counter() - t0:.0f} s wall, {args.duration:g} s simulated per run")
    return 0


if __name__ == "__main__":
    sys.exit(main())
