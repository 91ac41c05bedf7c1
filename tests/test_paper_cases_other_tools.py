"""The paper's cases in generic FMI masters: Case 1 and Case 2 exported as SSP run 600 s at a 0.05 s step in
libcosim and in fmpy's SSP runner, with each tendon model, in the pairing export-ssp picks from the loop
gains (docs/coupling.md); their hull surge is held against our master's default run of the same scenario."""
import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pytest

from orchestrator.app.runner import fmu_paths
from orchestrator.app.scenario import load_scenario
from orchestrator.engine.cosimulation import CoSimulation
from orchestrator.export.ssp import export_ssp

H = 0.05
T = 600.0
# Case 2 at Hs 2 m: at the paper's Hs 9 m its hull floods its top within a minute, in our master and in
# the monolithic reference alike (docs/model-decisions.md)
CASES = {"case1": {}, "case2": {"waves": {"Hs": 2.0}}}
# the step of our master's reference run: its default, except for the massless spring under Case 1's hull,
# where its force/force scheme (ijcsa) is itself 5.3 % from its own 0.005 s run at 0.05 s (2.4 % at 0.01 s),
# while the explicit tendon-motion exchange is 0.4 % from it (docs/other-tools.md)
REFERENCE_STEP = {("case1", "spring"): 0.005}


@pytest.fixture(scope="module")
def fmu_dir(built_fmus):
    return built_fmus["waves"].parent


def _scenario(case, tendon):
    return load_scenario(case).with_overrides({**CASES[case], "tendon": {"model": tendon},
                                               "run": {"duration": T, "macro_step": H, "output_interval": H}})


def _libcosim_surge(ssp: Path, steps: int) -> np.ndarray:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(H * 1e9)))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    idx = ex.slave_index_from_instance_name("hull")
    vr = next(v.reference for v in ex.slave_variables(idx) if v.name.decode() == "hinge_y")
    out = np.empty(steps)
    for k in range(steps):
        assert ex.step(1), f"libcosim stopped at step {k} (t = {k * H:g} s)"
        out[k] = obs.last_real_values(idx, [vr])[0]
    return out


def _fmpy_surge(ssp: Path) -> np.ndarray:
    from fmpy.ssp.ssd import read_ssv
    from fmpy.ssp.simulation import simulate_ssp
    with tempfile.TemporaryDirectory() as tmp:
        zipfile.ZipFile(ssp).extract("resources/tlp.ssv", tmp)
        ps = read_ssv(str(Path(tmp) / "resources/tlp.ssv"))
    # row t holds the outputs after the step that starts at t
    return simulate_ssp(str(ssp), stop_time=T, step_size=H, parameter_set=ps)["hull.hinge_y"]


@pytest.mark.slow
@pytest.mark.parametrize("tendon", ["beam", "spring"])
@pytest.mark.parametrize("case", list(CASES))
def test_the_paper_case_runs_600_s_in_libcosim_and_fmpy_within_2_percent_of_our_master(case, tendon, fmu_dir,
                                                                                       tmp_path):
    pytest.importorskip("libcosimpy")
    sc = _scenario(case, tendon)
    notes = []
    ssp = export_ssp(sc, tmp_path / f"{case}.ssp", fmu_dir, step=H, log=notes.append)
    assert notes[0].startswith("pairing tendon-motion")     # the heavy hull's pairing, picked from the gains
    steps = int(round(T / H))
    theirs = _libcosim_surge(ssp, steps)
    fmpy_surge = _fmpy_surge(ssp)
    assert fmpy_surge.size >= steps
    # the same explicit exchange of the same FMUs: the two tools agree to rounding
    np.testing.assert_allclose(fmpy_surge[:steps], theirs, rtol=0, atol=1e-9 * np.max(np.abs(theirs)))
    h_ref = REFERENCE_STEP.get((case, tendon), H)
    ref = sc.with_overrides({"run": {"macro_step": h_ref}})
    res = CoSimulation(ref, fmu_paths(fmu_dir, tendon), tmp_path / "ours", progress=False).run()
    assert res.status == "completed", res.message
    d = np.genfromtxt(tmp_path / "ours" / "timeseries.csv", delimiter=",", names=True)
    ours = d["hull_surge_m"][1:]           # every H (output_interval), after each of our steps
    rms = np.sqrt(np.mean(ours ** 2))
    err = np.sqrt(np.mean((theirs - ours[:steps]) ** 2)) / rms
    print(f"\n{case} {tendon}: libcosim/fmpy vs our master over {T:g} s at H = {H} s: {100 * err:.2f} % of "
          f"the surge RMS {rms:.2f} m ({notes[0]})")
    assert rms > 1.0                    # the sea moved the hull: not a rest state compared with itself
    assert err < 0.02
