"""First use on an empty kernel cache: the compile left to the run (serial, inside its first steps) against
the warm-up in front of it (orchestrator/app/warmup.py: child processes in parallel), in one process run.

    python benchmarks/bench_first_use.py [--case case1] [--tendon beam]

Each measurement gets a cache folder of its own (TLP_COSIM_CACHE_DIR), in a child process so that no
kernel is compiled in memory already. Prints the seconds of each and their ratio.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import textwrap

CHILD = textwrap.dedent("""
    import sys, time
    from orchestrator.app import build as b
    from orchestrator.app.runner import ensure_fmus, fmu_paths
    from orchestrator.app.scenario import load_scenario
    from orchestrator.app.warmup import warm_kernels
    from orchestrator.engine.cosimulation import CoSimulation
    case, tendon, mode, out = sys.argv[1:5]
    sc = load_scenario(case).with_overrides({"tendon": {"model": tendon}, "run": {"duration": 2.0}})
    d = ensure_fmus(b.BuildConfig(sc["build"]["tendon_nodes"], sc["build"]["hull_strips"]), log=lambda *_: None)
    paths = fmu_paths(d, tendon)
    t0 = time.perf_counter()
    if mode == "warm-up":
        warm_kernels(sc, paths, log=lambda *_: None, progress=False)
    t1 = time.perf_counter()
    CoSimulation(sc, paths, out + "/a", progress=False).run()
    t2 = time.perf_counter()
    CoSimulation(sc, paths, out + "/b", progress=False).run()
    t3 = time.perf_counter()
    # compile = warm-up + first run - a run with every kernel in memory
    print(t1 - t0, t2 - t1, t3 - t2)
""")


def measure(case: str, tendon: str, mode: str) -> tuple[float, float, float]:
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "TLP_COSIM_CACHE_DIR": os.path.join(tmp, "cache")}
        out = subprocess.run([sys.executable, "-c", CHILD, case, tendon, mode, tmp], env=env, cwd=tmp,
                             capture_output=True, text=True, check=True).stdout.split()
        return tuple(float(x) for x in out[-3:])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="case1")
    ap.add_argument("--tendon", default="beam")
    a = ap.parse_args()
    print(f"{a.case}, {a.tendon} tendon, empty kernel cache, {os.cpu_count()} cores")
    res = {}
    for mode in ("in the run", "warm-up"):
        warm, first, again = measure(a.case, a.tendon, mode)
        res[mode] = warm + first - again
        print(f"  {mode:10s}: warm-up {warm:6.1f} s, first 2 s run {first:6.1f} s, the same run again {again:5.2f} s: "
              f"compile {res[mode]:6.1f} s")
    print(f"warm-up / in-run compile: {res['warm-up'] / res['in the run']:.2f}")


if __name__ == "__main__":
    main()
