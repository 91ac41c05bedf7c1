"""Record our master's runs that tests/test_paper_cases_other_tools.py holds libcosim and fmpy against.

    python tests/data/record_other_tools_reference.py [--fmu-dir DIR]

For Case 1 (Hs 9 m) and Case 2 (Hs 2 m) with each tendon model, 600 s: our master's default run at
0.05 s, except for the spring under Case 1, where its own default (ijcsa) is 5.3 % from its 0.005 s
run and the reference is that run (docs/other-tools.md). Case 2's spring run was recorded when the
default was still ijcsa (now the explicit tendon-motion exchange, 0.28 % from the converged run where
ijcsa is 0.44 %: docs/coupling.md); it stays a run of our master within the test's 2 %. The hull surge every 0.1 s goes into
``other_tools_reference.npz`` beside this script, one array per ``<case>-<tendon>``, with the
commit it was recorded at. The test compares to 2 % of the RMS: far above the last bits that another
CPU's compiled kernels change, far below what a broken exchange gives. Recorded rather than run in
the test because the 0.005 s run alone takes two to four minutes of CI. Re-record (and say why in
the commit) when a change is meant to alter these runs.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))
CASES = {"case1": {}, "case2": {"waves": {"Hs": 2.0}}}
REFERENCE_STEP = {("case1", "spring"): 0.005}
T = 600.0


def one(args):
    case, tendon, fmu_dir = args
    from orchestrator.app.runner import run_scenario
    from orchestrator.app.scenario import load_scenario
    h = REFERENCE_STEP.get((case, tendon), 0.05)
    sc = load_scenario(case).with_overrides({**CASES[case], "tendon": {"model": tendon},
                                             "run": {"duration": T, "macro_step": h, "output_interval": 0.1}})
    with tempfile.TemporaryDirectory() as tmp:
        res = run_scenario(sc, Path(tmp), fmu_dir=fmu_dir, progress=False, log=lambda *a: None)
        assert res.status == "completed", res.message
        d = np.genfromtxt(Path(tmp) / "timeseries.csv", delimiter=",", names=True)
    return f"{case}-{tendon}", np.column_stack([d["time_s"], d["hull_surge_m"]])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu-dir", help="built FMUs (default: build them into a temporary folder)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        fmu_dir = args.fmu_dir
        if fmu_dir is None:
            from orchestrator.app.build import BuildConfig, build_all
            build_all(Path(tmp), BuildConfig(), log=lambda *a: None)
            fmu_dir = tmp
        jobs = [(c, t, str(fmu_dir)) for c in CASES for t in ("beam", "spring")]
        with ProcessPoolExecutor(2) as pool:
            runs = dict(pool.map(one, jobs))
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=HERE).stdout.strip()
    np.savez_compressed(HERE / "other_tools_reference.npz", commit=commit, **runs)
    print(f"wrote {HERE / 'other_tools_reference.npz'}: {', '.join(runs)} (commit {commit[:10]})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
