"""The paper's cases in generic FMI masters: Case 1 and Case 2 exported as SSP run 600 s at a 0.05 s step in
libcosim and in fmpy's SSP runner, with each tendon model, in the pairing export-ssp picks from the loop
gains (docs/coupling.md); their hull surge is held against our master's run of the same scenario,
recorded by tests/data/record_other_tools_reference.py: point by point over the first 60 s, and by its
standard deviation over the rest."""
import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pytest

from orchestrator.app.scenario import load_scenario
from orchestrator.export.ssp import export_ssp

H = 0.05
T = 600.0
# Case 2 at Hs 2 m: at the paper's Hs 9 m the tendon of seed 1 goes slack at 35 s (docs/model-decisions.md)
CASES = {"case1": {}, "case2": {"waves": {"Hs": 2.0}}}
# our master's runs every 0.1 s: its default step, except for the massless spring under Case 1's hull,
# where its force/force scheme (ijcsa) is itself 5.3 % from its own 0.005 s run at 0.05 s (2.4 % at
# 0.01 s) and the reference is that run (docs/other-tools.md)
REFERENCE = Path(__file__).parent / "data" / "other_tools_reference.npz"
# a broken exchange (a step of lag, a wrong sign, the other pairing) is off by tens of per cent or
# diverges; the exchange as built is 0.1 to 0.4 % off (docs/other-tools.md); another CPU's last bits
# move it by far less
TOLERANCE = 0.02
# Over 600 s a point-by-point comparison no longer converges at the paper's reading of the added mass
# (our master against the monolithic reference, or against itself at another step: docs/coupling.md),
# so the first 60 s are held point by point (measured 0.03-0.8 %) and the rest by the surge's standard
# deviation (measured +0.6 / +2.1 / -0.1 / -6.1 % for Case 1 beam, spring, Case 2 beam, spring: the
# spring's explicit exchange is the least accurate); a broken exchange is off by tens of per cent
STD_TOLERANCE = 0.08
EARLY = 60.0


@pytest.fixture(scope="module")
def reference():
    return dict(np.load(REFERENCE))


@pytest.fixture(scope="module")
def exported(fmu_dir, tmp_path_factory):
    """export(case, tendon) -> the SSP, written once per process (the libcosim and fmpy tests share it)."""
    cache = {}

    def export(case, tendon) -> Path:
        if (case, tendon) not in cache:
            sc = load_scenario(case).with_overrides({**CASES[case], "tendon": {"model": tendon},
                                                     "run": {"duration": T, "macro_step": H}})
            notes = []
            ssp = export_ssp(sc, tmp_path_factory.mktemp("ssp") / f"{case}-{tendon}.ssp", fmu_dir, step=H,
                             log=notes.append)
            assert notes[0].startswith("pairing tendon-motion")   # the heavy hull's, picked from the gains
            cache[case, tendon] = ssp
        return cache[case, tendon]
    return export


def _libcosim_surge(ssp: Path, steps: int) -> np.ndarray:
    """The hull's hinge_y after each of ``steps`` fixed steps of libcosim."""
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
    """The hull's hinge_y after each step of fmpy's SSP runner over T (row t holds the outputs after the
    step that starts at t)."""
    from fmpy.ssp.ssd import read_ssv
    from fmpy.ssp.simulation import simulate_ssp
    with tempfile.TemporaryDirectory() as tmp:
        zipfile.ZipFile(ssp).extract("resources/tlp.ssv", tmp)
        ps = read_ssv(str(Path(tmp) / "resources/tlp.ssv"))
    return simulate_ssp(str(ssp), stop_time=T, step_size=H, parameter_set=ps)["hull.hinge_y"]


def _against_ours(theirs: np.ndarray, reference: dict, case: str, tendon: str, tool: str) -> tuple[float, float]:
    """(the relative RMS difference of the surge from our master's over the first ``EARLY`` s, the relative
    difference of the surge's standard deviation over ``EARLY``-``T`` s), after each step against our
    master's every 0.1 s."""
    steps = int(round(T / H))
    ours = reference[f"{case}-{tendon}"][1:steps // 2 + 1, 1]   # t = 0.1, 0.2, ... T
    assert theirs.size >= steps, f"{tool} gave {theirs.size} of {steps} steps"
    mine = theirs[:steps][1::2]                           # after steps 2, 4, ...: t = 0.1, 0.2, ...
    k = int(round(EARLY / 0.1))
    rms = np.sqrt(np.mean(ours[:k] ** 2))
    early = float(np.sqrt(np.mean((mine[:k] - ours[:k]) ** 2)) / rms)
    late = float(np.std(mine[k:]) / np.std(ours[k:]) - 1)
    print(f"\n{case} {tendon}: {tool} vs our master at H = {H} s: {100 * early:.2f} % of the surge RMS over the "
          f"first {EARLY:g} s, surge std over {EARLY:g}-{T:g} s {100 * late:+.2f} %")
    assert rms > 0.1                    # the sea moved the hull: not a rest state compared with itself
    return early, late


@pytest.mark.slow
@pytest.mark.parametrize("tendon", ["beam", "spring"])
@pytest.mark.parametrize("case", list(CASES))
def test_the_paper_case_runs_600_s_in_libcosim_within_2_percent_of_our_master(case, tendon, exported, reference):
    pytest.importorskip("libcosimpy")
    ssp = exported(case, tendon)
    theirs = _libcosim_surge(ssp, int(round(T / H)))
    early, late = _against_ours(theirs, reference, case, tendon, "libcosim")
    assert early < TOLERANCE and abs(late) < STD_TOLERANCE


@pytest.mark.slow
@pytest.mark.parametrize("tendon", ["beam", "spring"])
@pytest.mark.parametrize("case", list(CASES))
def test_the_paper_case_runs_600_s_in_fmpy_within_2_percent_of_our_master_and_as_in_libcosim(
        case, tendon, exported, reference):
    ssp = exported(case, tendon)
    theirs = _fmpy_surge(ssp)
    early, late = _against_ours(theirs, reference, case, tendon, "fmpy")
    assert early < TOLERANCE and abs(late) < STD_TOLERANCE
    if pytest.importorskip("libcosimpy"):
        # the same explicit exchange of the same FMUs: the two tools agree to rounding (first 20 s)
        first = _libcosim_surge(ssp, int(round(20.0 / H)))
        np.testing.assert_allclose(theirs[:first.size], first, rtol=0, atol=1e-9 * np.max(np.abs(first)))
