"""600 s runs of the present code against the same runs of the numpy implementation (before the
compiled kernels; its commit is in tests/data/reference_runs.npz), every 0.5 s.

The reference runs used a coupling tolerance of 1e-11 (relative force residual), so that what is
compared is the physics and not where two Newton iterations stop inside a looser tolerance: at the
default 1e-6, Case 1 free vibration differs by 1e-3 of the RMS between the two codes, and each code
by as much from its own tight-tolerance run (docs/coupling.md). The numpy code's hull Newton
iteration ended unconverged at its 10-pass limit in about 1 % of substeps, silently; with waves
that changed Case 1's response by 6e-5 of its RMS, so the Case 1 waves and Case 2 free references
were run with that limit raised to 200 (nothing else changed). Both CSVs carry 10 significant
digits; agreement is required to 1e-8 of each signal's standard deviation, as the issue asked, plus
the rounding floor of the files, and is about 1e-10 in fact.

The numpy code's physics is that of the first round: no hull added mass, and the hull's buoyancy at
the elevation at y = 0. The free vibrations (still water: the elevation is zero everywhere) are
compared with ``added_mass = "none"``; the runs in waves can no longer be, since the buoyancy takes the
elevation at the hull's waterline (docs/model-decisions.md), and their recorded references are kept
in the file for the record only. The kernels in waves are checked against the numpy code one step at
a time in tests/test_kernels_reference.py.
"""
from pathlib import Path

import numpy as np
import pytest

from orchestrator.engine.cosimulation import CoSimulation
from orchestrator.app.runner import fmu_paths
from orchestrator.app.scenario import load_scenario

pytestmark = pytest.mark.slow
REF = np.load(Path(__file__).parent / "data" / "reference_runs.npz")
COLS = list(REF["columns"])
TIGHT = {"coupling_rel_tol": 1e-11, "coupling_iterations": 12}
CASES = {
    "case1_free": ("case1", {"forcing": "none", "initial_offset": 2.0, **TIGHT}, {}),
    "case2_free": ("case2", {"forcing": "none", "initial_offset": 2.0, **TIGHT}, {}),
}
FIRST_ROUND = {"added_mass": "none", "strip_rule": "midpoint"}     # the numpy code's hull: no added mass


@pytest.mark.parametrize("name", list(CASES))
def test_600s_run_matches_the_numpy_implementation(fmu_dir, tmp_path, name):
    preset, run, waves = CASES[name]
    sc = load_scenario(preset).with_overrides({"run": {"duration": 600.0, **run}, "waves": waves,
                                                "hull": FIRST_ROUND})
    res = CoSimulation(sc, fmu_paths(fmu_dir, "beam"), tmp_path, progress=False).run()
    assert res.status == "completed", res.message
    d = np.genfromtxt(tmp_path / "timeseries.csv", delimiter=",", names=True)[::5]
    ref = REF[name]
    np.testing.assert_array_equal(d["time_s"], ref[0])
    for i, c in enumerate(COLS[1:], start=1):
        x, r = d[c], ref[i]
        if c == "hinge_fy_N":
            # at t = 0 the present code reports the tendon's static pull on the offset top, its start
            # force since issue 15 (the numpy code reported zero there, and a Case 2 spring from an
            # offset failed on it); from the first step on the two are the same physics
            x, r = x[1:], r[1:]
        scale = np.std(r)
        if scale == 0.0:
            assert np.all(x == r), c
            continue
        err = np.sqrt(np.mean((x - r) ** 2)) / scale
        # both files round to 10 significant digits: a uniform error of one unit of the last digit,
        # RMS unit / sqrt(12) each; relative to a small spread about a large mean (Case 2's tilted
        # pitch: 0.4627 rad, std 1.1e-3) that floor alone is a few 1e-8
        unit = 10.0 ** (np.floor(np.log10(np.max(np.abs(r)))) - 9)
        floor = np.sqrt(2.0 / 12.0) * unit / scale
        assert err < 1e-8 + 3 * floor, (name, c, err, floor)
