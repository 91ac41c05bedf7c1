"""Speed of the default beam scenario: simulated seconds per wall second, the co-simulation against the
monolithic reference in the same run, where the time goes, and the peak memory.

Run:  python benchmarks/bench_cosim.py [--duration 3600] [--case case1]

The co-simulation is the default ``tlp-cosim run`` (waves on hull and tendon, Hs 9 m, beam tendon of
50 nodes, macro step 0.05 s, motion/force Newton coupling), streaming timeseries.csv to a temporary
folder; the monolithic reference integrates the same physics at the same 0.05 s step, and again at the
hull's internal substep (0.01 s), the like-for-like comparison of accuracy (over --substep-duration).
"""
import argparse
import resource
import sys
import tempfile
import time
from pathlib import Path

from orchestrator.runner import run_monolithic, run_scenario
from orchestrator.scenario import load_scenario


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=3600.0)
    ap.add_argument("--case", default="case1")
    ap.add_argument("--skip-monolithic", action="store_true")
    ap.add_argument("--substep-duration", type=float, default=600.0,
                    help="simulated seconds of the monolithic run at the FMUs' substep (its speed per simulated "
                         "second is constant; default %(default)s s)")
    a = ap.parse_args()
    sc = load_scenario(a.case).with_overrides({"run": {"duration": a.duration}})
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        co = run_scenario(sc, Path(tmp) / "cosim", progress=False, log=lambda *_: None)
        wall_co = time.perf_counter() - t0
        rss_co = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(f"scenario {a.case}, {a.duration:g} s of sea, macro step {sc['run']['macro_step']} s, "
              f"python {sys.version.split()[0]}")
        print(f"co-simulation: {co.status}, wall {wall_co:.1f} s, {co.end_time / wall_co:.1f} simulated s per wall s, "
              f"peak RSS {rss_co:.0f} MB")
        t = co.timing
        total = sum(t.values())
        for k in ("hull", "tendon", "waves", "master"):
            print(f"  {k:7s} {t.get(k, 0.0):8.1f} s  {100 * t.get(k, 0.0) / wall_co:5.1f} %")
        print(f"  (accounted {total:.1f} s of {wall_co:.1f} s; the rest is set-up and recording)")
        iters = co.diagnostics.get("corrector_iterations", 0) / max(co.diagnostics.get("macro_steps", 1), 1)
        print(f"  corrector iterations per macro step: {iters:.2f}")
        if not a.skip_monolithic:
            t0 = time.perf_counter()
            mo = run_monolithic(sc, Path(tmp) / "mono", progress=False, dt=sc["run"]["macro_step"])
            wall_mo = time.perf_counter() - t0
            print(f"monolithic:    {mo.status}, wall {wall_mo:.1f} s, {mo.end_time / wall_mo:.1f} simulated s per wall s")
            print(f"co-simulation wall / monolithic wall = {wall_co / wall_mo:.2f}")
            # the FMUs integrate on substeps of max_substep: the monolithic at that step has the same accuracy
            sub = min(sc["hull"]["max_substep"], sc["tendon"]["max_substep"])
            short = sc.with_overrides({"run": {"duration": min(a.substep_duration, a.duration)}})
            t0 = time.perf_counter()
            ms = run_monolithic(short, Path(tmp) / "mono_sub", progress=False, dt=sub)
            wall_ms = time.perf_counter() - t0
            rate_ms = ms.end_time / wall_ms
            print(f"monolithic at the hull's substep {sub:g} s ({ms.end_time:g} s of sea): {ms.status}, "
                  f"wall {wall_ms:.1f} s, {rate_ms:.1f} simulated s per wall s")
            print(f"co-simulation / monolithic at the same step, per simulated second = "
                  f"{(co.end_time / wall_co) ** -1 / rate_ms ** -1:.2f}")


if __name__ == "__main__":
    main()
