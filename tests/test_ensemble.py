"""Ensembles on a local Dask cluster: the summary against single runs of the same seeds, reproducibility
across workers, failure isolation, a killed worker, an interrupted ensemble and its rerun."""
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from orchestrator.campaigns.ensemble import ensemble_statistics, expand, gumbel_fit, parse_list, run_ensemble
from orchestrator.app.runner import run_scenario
from orchestrator.app.scenario import load_scenario

pytestmark = pytest.mark.slow
T = 10.0          # s per realisation: a few seconds of wall time each
TRANSIENT = 2.0


def base():
    return load_scenario("case1").with_overrides({"run": {"duration": T}})


def test_summary_matches_single_runs_of_the_same_seeds(fmu_dir, tmp_path):
    reals = expand(base(), [1, 2, 3])
    info = run_ensemble(reals, tmp_path / "ens", workers=2, transient=TRANSIENT, fmu_dir=fmu_dir, log=lambda *_: None)
    assert (info["completed"], info["failed"], info["lost"]) == (3, 0, 0)
    import pandas as pd
    summary = pd.read_csv(tmp_path / "ens" / "summary.csv")
    assert list(summary["seed"]) == [1, 2, 3]
    assert len(set(summary["worker"])) >= 1
    for r in reals:
        alone = tmp_path / f"alone{r.key['seed']}"
        res = run_scenario(r.scenario, alone, fmu_dir=fmu_dir, progress=False, log=lambda *_: None)
        assert res.status == "completed"
        # the same time series, to the last written digit, whichever worker ran it
        assert (alone / "timeseries.csv").read_bytes() == \
            (tmp_path / "ens" / "runs" / r.folder / "timeseries.csv").read_bytes()
        # and the same netCDF as `run` writes; no figure per realisation unless asked
        assert (tmp_path / "ens" / "runs" / r.folder / "results.nc").is_file()
        assert not (tmp_path / "ens" / "runs" / r.folder / "summary.png").exists()
        d = np.genfromtxt(alone / "timeseries.csv", delimiter=",", names=True)
        y = d["hull_surge_m"][d["time_s"] >= TRANSIENT]
        row = summary[summary["seed"] == r.key["seed"]].iloc[0]
        assert row["surge_m_std"] == pytest.approx(np.std(y), rel=1e-12)
        assert row["surge_m_max"] == pytest.approx(y.max(), rel=1e-12)
        # fatigue per realisation: Miner's damage of the same window's axial stress
        from fmus.tendon.properties import TendonProperties
        from orchestrator.analysis.fatigue import miner_damage
        T = d["top_tension_N"][d["time_s"] >= TRANSIENT]
        want = miner_damage(T / TendonProperties().steel_area, d["time_s"][-1] - TRANSIENT)
        assert row["tension_fatigue_damage_per_year"] == pytest.approx(want["damage_per_year"], rel=1e-9)


def test_workers_are_bounded_by_the_realisations_and_the_cores(fmu_dir, tmp_path):
    said = []
    info = run_ensemble(expand(base(), [1]), tmp_path / "ens", workers=256, transient=TRANSIENT, fmu_dir=fmu_dir,
                        log=said.append)
    assert info["completed"] == 1
    assert f"ensemble: 1 worker for 1 realisation on {os.cpu_count()} cores (--workers 256)" in said


def test_a_failing_realisation_is_recorded_and_the_others_go_on(fmu_dir, tmp_path):
    # a hull allowed only 0.01 rad of pitch: Hs 9 m breaks that within 8 s, Hs 0.5 m does not
    reals = expand(base().with_overrides({"hull": {"max_pitch": 0.01}}), [1], [0.5, 9.0])
    info = run_ensemble(reals, tmp_path / "ens", workers=2, transient=TRANSIENT, fmu_dir=fmu_dir, log=lambda *_: None)
    rows = {json.loads((tmp_path / "ens" / "runs" / r.folder / "summary.json").read_text())["Hs_m"]:
            json.loads((tmp_path / "ens" / "runs" / r.folder / "summary.json").read_text()) for r in reals}
    assert rows[0.5]["status"] == "completed"
    assert rows[9.0]["status"] == "failed" and "exceeds max_pitch" in rows[9.0]["message"]
    assert rows[9.0]["end_time_s"] < T
    assert (info["completed"], info["failed"]) == (1, 1)
    # every JSON file is strict JSON (RFC 8259: no NaN or Infinity, which jq, JavaScript and Go refuse);
    # the statistics a 2-run ensemble cannot give are null, and a row's nulls read back as NaN
    names = set()
    for p in (tmp_path / "ens").rglob("*.json"):
        json.loads(p.read_text(), parse_constant=lambda c: pytest.fail(f"{p.name} holds {c}"))
        names.add(p.name)
    assert {"ensemble.json", "summary.json", "run.json"} <= names
    from orchestrator.app.atomic import json_text, read_json_row
    assert json.loads(json_text({"a": np.nan, "b": np.float64(-np.inf), "c": np.array([1.5, np.nan]), "d": np.int64(3)})) \
        == {"a": None, "b": None, "c": [1.5, None], "d": 3}
    row = read_json_row('{"status": "failed", "surge_m_max": null}')
    assert row["status"] == "failed" and np.isnan(row["surge_m_max"])


def _start(out, seeds, workers, fmu_dir):
    cmd = [sys.executable, "-m", "orchestrator.cli", "ensemble", "case1", "--seeds", seeds, "--duration", str(T),
           "--transient", str(TRANSIENT), "--workers", str(workers), "--fmu-dir", str(fmu_dir), "--out", str(out)]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            cwd=Path(__file__).parents[1])


def _finished(out):
    """The summaries of finished runs: a run is written in a hidden ".partial" folder, then renamed."""
    runs = out / "runs"
    return [p for p in runs.glob("*/summary.json") if not p.parent.name.startswith(".")] if runs.is_dir() else []


def _wait_for_done(out, n, proc, timeout=180):
    t0 = time.time()
    while time.time() - t0 < timeout:
        done = _finished(out)
        if len(done) >= n:
            return done
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.2)
    raise AssertionError("no realisation finished in time")


def test_killing_a_worker_loses_nothing_and_the_ensemble_completes(fmu_dir, tmp_path):
    psutil = pytest.importorskip("psutil")
    out = tmp_path / "ens"
    proc = _start(out, "1-6", 2, fmu_dir)
    first = _wait_for_done(out, 1, proc)
    before = {p.parent.name: p.parent.joinpath("timeseries.csv").stat().st_mtime_ns for p in first}
    workers = [c for c in psutil.Process(proc.pid).children(recursive=True) if "python" in c.name().lower()]
    assert workers, "no worker process found"
    workers[0].send_signal(signal.SIGKILL)
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr
    summary = (out / "summary.csv").read_text().splitlines()
    assert len(summary) == 7 and all(",completed," in line for line in summary[1:])
    for tag, mtime in before.items():      # what was done before the kill was not redone
        assert (out / "runs" / tag / "timeseries.csv").stat().st_mtime_ns == mtime


def test_an_interrupted_ensemble_keeps_what_it_finished_and_the_rerun_completes_the_rest(fmu_dir, tmp_path):
    out = tmp_path / "ens"
    proc = _start(out, "1-4", 1, fmu_dir)
    first = _wait_for_done(out, 1, proc)
    os.killpg(proc.pid, signal.SIGKILL)          # the master and its workers, mid-realisation
    proc.wait()
    finished = {p.parent.name: p.parent.joinpath("timeseries.csv").read_bytes() for p in _finished(out)}
    assert len(finished) >= len(first)
    assert len(finished) < 4
    # every folder without a leading dot is complete: the partial ones are hidden and never counted
    for d in (out / "runs").iterdir():
        assert d.name.startswith(".") or (d / "summary.json").is_file()
    proc = _start(out, "1-4", 1, fmu_dir)
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr
    assert f"{len(finished)} already done" in stderr
    for tag, data in finished.items():
        assert (out / "runs" / tag / "timeseries.csv").read_bytes() == data
    assert len(_finished(out)) == 4
    assert not list((out / "runs").glob(".*.partial-*"))


def test_a_ctrl_c_says_what_finished_and_that_the_same_command_resumes(fmu_dir, tmp_path):
    """A Ctrl-C'd ensemble said only "interrupted"."""
    out = tmp_path / "ens"
    proc = _start(out, "1-60", 1, fmu_dir)       # more than it can finish before the Ctrl-C
    _wait_for_done(out, 1, proc)
    os.killpg(proc.pid, signal.SIGINT)
    _, stderr = proc.communicate(timeout=180)
    assert proc.returncode == 130, stderr[-1500:]
    done = len(_finished(out))
    assert re.search(rf"interrupted: {done} of 60 realisations finished and are kept in \S+; the same command runs "
                     rf"the other {60 - done} and writes the summary", stderr), stderr[-1500:]


def test_gumbel_fit_recovers_its_parameters_and_confidence_intervals_shrink():
    from scipy import stats
    rng = np.random.default_rng(11)
    x = stats.gumbel_r.rvs(10.0, 2.0, size=4000, random_state=rng)
    fit = gumbel_fit(x)
    # standard errors of the ML estimates for n = 4000: about 0.035 (loc) and 0.025 (scale)
    assert fit["loc"] == pytest.approx(10.0, abs=0.15)
    assert fit["scale"] == pytest.approx(2.0, abs=0.1)

    from orchestrator.analysis.extreme_samples import extreme_sample

    def rows(n):
        r = np.random.default_rng(n)
        out = []
        for _ in range(n):
            x = 8.0 + np.convolve(r.normal(size=1100), np.ones(10) / 10, "same")      # 540 s at 0.5 s
            ext = {"surge_max": extreme_sample(x, 0.5, 60.0), "tension_max": extreme_sample(6e7 + 1e6 * x, 0.5, 60.0),
                   "tension_min": extreme_sample(6e7 + 1e6 * x, 0.5, 60.0, sign=-1.0)}
            out.append({"case": "c", "tendon": "beam", "Hs_m": 9.0, "Tp_s": 0.0, "status": "completed",
                        "surge_m_std": r.normal(2.0, 0.3), "pitch_rad_std": 0.01, "tension_N_std": 1e5,
                        "tendon_probe_m_std": 1.0, "extremes": ext})
        return out
    widths = []
    for n in (10, 40, 160):
        g = ensemble_statistics(rows(n), 540.0)[0]
        widths.append(g["surge_m_std_ci_hi"] - g["surge_m_std_ci_lo"])
        # the MPM over 3 hours lies above the MPM over one run, the least tension below, by every method
        for m in ("runs", "blocks", "pot", "rice"):
            assert g[f"surge_max_{m}_mpm_10800s_m"] > g[f"surge_max_{m}_mpm_540s_m"], m
            assert g[f"tension_min_{m}_mpm_10800s_N"] < g[f"tension_min_{m}_mpm_540s_N"], m
            assert g[f"tension_min_{m}_mpm_10800s_ci_lo_N"] < g[f"tension_min_{m}_mpm_10800s_N"] \
                < g[f"tension_min_{m}_mpm_10800s_ci_hi_N"], m
    # the t-interval shrinks as 1 / sqrt(n): a factor 2 per 4 times the runs, to sampling scatter
    assert widths[0] / widths[1] == pytest.approx(2.0, rel=0.35)
    assert widths[1] / widths[2] == pytest.approx(2.0, rel=0.35)


def test_grid_parsing_and_bad_input():
    assert parse_list("1-3,7", int) == [1, 2, 3, 7]
    assert parse_list("6,9.5") == [6.0, 9.5]
    with pytest.raises(ValueError, match="not an integer"):
        parse_list("1,x", int)
    with pytest.raises(ValueError, match="repeats"):
        expand(base(), [1, 1])
    from orchestrator.cli import main
    assert main(["ensemble", "case1", "--seeds", "3-1"]) == 2


@pytest.mark.parametrize("damage", ["{garbage", "[1, 2]", ""])
def test_a_damaged_summary_of_a_realisation_is_run_again_with_a_note(damage, fmu_dir, tmp_path):
    """A realisation's summary.json that is not JSON, or not an object, once stopped every rerun ("error:
    Expecting property name", or an internal AttributeError): that realisation runs again, said so."""
    reals = expand(base(), [1])
    run_ensemble(reals, tmp_path / "ens", workers=1, transient=TRANSIENT, fmu_dir=fmu_dir, log=lambda *_: None)
    summary = tmp_path / "ens" / "runs" / reals[0].folder / "summary.json"
    good = json.loads(summary.read_text())
    summary.write_text(damage)
    lines = []
    info = run_ensemble(reals, tmp_path / "ens", workers=1, transient=TRANSIENT, fmu_dir=fmu_dir, log=lines.append,
                        figures=True)
    assert info["completed"] == 1
    assert (summary.parent / "summary.png").is_file() and (summary.parent / "results.nc").is_file()
    assert any("summary.json is missing or damaged: that realisation runs again" in m for m in lines), lines
    assert json.loads(summary.read_text())["surge_m_std"] == good["surge_m_std"]
