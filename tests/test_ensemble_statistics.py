"""What an ensemble's statistics do with failed runs, small ensembles and slow narrow-band responses
(orchestrator/campaigns/ensemble.py, orchestrator/analysis/extreme_estimates.py), on records written
as a run would write them, with no FMU."""
import csv
import math
from types import SimpleNamespace

import numpy as np
import pytest

from orchestrator.analysis.extreme_estimates import extreme_estimates
from orchestrator.analysis.extreme_samples import extreme_sample
from orchestrator.analysis.extremes import gumbel_ml
from orchestrator.app.scenario import load_scenario
from orchestrator.app.atomic import write_csv
from orchestrator.campaigns.ensemble import _summarise, ensemble_statistics, extremes_table
from orchestrator.engine.outputs import probe_column

DT = 0.5
D = 10800.0


def _write_run(folder, t, surge, tension):
    sc = load_scenario("case1")
    folder.mkdir(parents=True)
    cols = {"time_s": t, "hull_surge_m": surge, "hull_pitch_rad": 0.01 * surge, "top_tension_N": tension,
            probe_column(sc["tendon"]["probe_height"]): 0.5 * surge}
    with open(folder / "timeseries.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        w.writerows(zip(*cols.values()))
    return sc


def _row(tmp_path, i, x, failed, analysis):
    t = np.arange(x.size) * DT
    sc = _write_run(tmp_path / f"r{i}", t, 10.0 + x, 5e7 + 2e6 * x)
    res = SimpleNamespace(status="failed" if failed else "completed", message="tendon slack" if failed else "",
                          end_time=float(t[-1]), wall_time=1.0)
    return _summarise(sc, f"r{i}", tmp_path / f"r{i}", res, analysis)


def test_runs_failing_before_the_cut_are_censored_at_their_failure_not_dropped(tmp_path):
    """12 runs complete 600 s; 3 fail at 30 s, before the 100 s cut, at a surge of 10 + 4 m. Each enters
    every extreme as one censored observation at its value at failure, and is counted."""
    analysis = {"transient_s": 100.0, "block_s": 120.0, "version": 0}
    rng = np.random.default_rng(3)
    rows = [_row(tmp_path, i, np.convolve(rng.normal(size=1201), np.ones(10) / 3, "same"), False, analysis)
            for i in range(12)]
    for i in range(12, 15):
        x = np.linspace(0.0, 4.0, 61)                # fails at 30 s with surge 14 m, tension 58 MN
        rows.append(_row(tmp_path, i, x, True, analysis))
    failed = rows[12]
    assert failed["failed_before_cut"] and failed["window_s"] == 0.0
    assert failed["extremes"]["surge_max"]["maximum"] == pytest.approx(14.0)
    assert failed["extremes"]["surge_max"]["maximum_censored"]
    assert failed["extremes"]["tension_min"]["maximum"] == pytest.approx(-5.8e7)
    g = ensemble_statistics(rows, 500.0)[0]
    assert g["n_failed"] == 3 and g["n_failed_before_cut"] == 3
    assert g["surge_max_runs_n"] == 15 and g["surge_max_runs_n_censored"] == 3
    assert "3 censored" in g["surge_max_runs_mpm_10800s_flag"]
    # the fit with them lies above the fit without them: they say "at least 14 m"
    dropped = ensemble_statistics(rows[:12], 500.0)[0]
    assert g["surge_max_runs_mpm_10800s_m"] > dropped["surge_max_runs_mpm_10800s_m"]
    # the count is a column of ensemble_statistics.csv
    write_csv(tmp_path / "ensemble_statistics.csv", [g])
    with open(tmp_path / "ensemble_statistics.csv") as f:
        got = next(csv.DictReader(f))
    assert got["n_failed_before_cut"] == "3" and got["surge_max_runs_n_censored"] == "3"
    # fatigue: the completed runs only, with their life
    assert g["tension_fatigue_n_runs"] == 12
    assert g["tension_fatigue_life_years"] == pytest.approx(1.0 / g["tension_fatigue_damage_per_year_mean"])
    assert rows[0]["tension_fatigue_life_years"] == pytest.approx(1.0 / rows[0]["tension_fatigue_damage_per_year"])


def test_a_small_ensemble_says_why_each_method_gave_no_estimate():
    """4 runs of 300 s: runs, blocks and pot cannot fit and say why, on the table the console prints and
    in a column; Rice, not validated for the least tension, is marked so."""
    rng = np.random.default_rng(4)
    rows = []
    for _ in range(4):
        x = np.convolve(rng.normal(size=601), np.ones(10) / 3, "same")
        ext = {"surge_max": extreme_sample(10 + x, DT, 120.0), "tension_max": extreme_sample(5e7 + 2e6 * x, DT, 120.0),
               "tension_min": extreme_sample(5e7 + 2e6 * x, DT, 120.0, sign=-1.0)}
        rows.append({"case": "case1", "tendon": "beam", "Hs_m": 9.0, "Tp_s": 0.0, "status": "completed",
                     "surge_m_std": 1.0, "pitch_rad_std": 0.01, "tension_N_std": 1e5, "tendon_probe_m_std": 1.0,
                     "extremes": ext})
    g = ensemble_statistics(rows, 300.0)[0]
    assert g["surge_max_runs_reason"] == "too few run maxima: 4, 10 needed (one per run; give more seeds)"
    assert g["surge_max_blocks_reason"].startswith("too few block maxima: 8, 10 needed (blocks of 120 s")
    assert g["surge_max_pot_reason"].startswith("too few exceedances")
    assert g["surge_max_rice_reason"] == ""
    assert math.isfinite(g["surge_max_rice_mpm_10800s_m"])
    assert g["surge_max_rice_mpm_10800s_flag"] == "extrapolated; not validated"      # 36 times one run
    assert g["tension_min_lead_mpm_10800s_method"] == ""               # only runs is validated for it
    assert math.isnan(g["tension_min_lead_mpm_10800s_N"])
    text = "\n".join(extremes_table([g], (D,)))
    assert "runs    none: too few run maxima: 4" in text
    assert "tension_min over 10800 s: no validated method (runs) gave an estimate" in text
    assert "surge_max over 10800 s: no validated method (blocks, pot) gave an estimate" in text
    assert "(extrapolated; not validated for this extreme)" in text
    assert "tension_max over 10800 s: no validated method (blocks, pot) gave an estimate" in text


def _narrow(n, T, rng):
    """A slow narrow-band Gaussian response of unit variance: one resonance at 112 s, 5 % damping (the
    shape of Case 2's surge)."""
    N = int(round(T / DT))
    f = np.fft.rfftfreq(N, DT)
    fn, zeta = 1 / 112, 0.05
    S = 1 / ((1 - (f / fn) ** 2) ** 2 + (2 * zeta * f / fn) ** 2)
    S[0] = 0.0
    S /= S.sum() * f[1]
    X = (rng.normal(size=(n, f.size)) + 1j * rng.normal(size=(n, f.size))) * np.sqrt(S * f[1]) * N / 2
    return np.fft.irfft(X, n=N, axis=1)


def test_the_fallback_for_a_slow_narrow_band_response_gives_an_estimate_that_covers_the_truth():
    """Case 2's surge: 12 runs of 600 s hold about 5 cycles each, too few to decluster into 30
    exceedances, and pot says so, naming the narrow band. The docs' fallback, the runs' maxima, gives an
    estimate whose interval holds the true 3-hour MPM (from 300 three-hour records), and the summary
    leads with a validated method."""
    rng = np.random.default_rng(8)
    true = float(gumbel_ml(_narrow(300, D, rng).max(axis=1))[0])
    samples = [extreme_sample(r, DT, 280.0) for r in _narrow(12, 600.0, rng)]
    e = extreme_estimates(samples, [D])
    assert math.isnan(e["pot_mpm_10800s"]) and "narrow-band" in e["pot_reason"]
    assert e["runs_reason"] == ""
    assert e["runs_mpm_10800s_ci_lo"] <= true <= e["runs_mpm_10800s_ci_hi"], (true, e["runs_mpm_10800s"])


def test_a_grid_of_what_the_sea_does_not_take_is_refused():
    """A tabulated sea takes its Hs from its table: a grid of Hs would be the same runs under other names."""
    from orchestrator.campaigns.ensemble import expand
    sc = load_scenario("case1").with_overrides({"waves": {"spectrum": "table", "Hs": 0.0,
                                                          "spectrum_table": "0.05:10,0.1:20,0.15:5"}})
    with pytest.raises(ValueError, match="takes its Hs from its spectrum_table, so every Hs would be the same runs"):
        expand(sc, [1], [6.0, 9.0])
    with pytest.raises(ValueError, match="does not take a peak period"):
        expand(load_scenario("case1"), [1], None, [10.0, 12.0])
    assert len(expand(sc, [1, 2])) == 2
    # no random phases (a regular wave), or no sea at all (free vibration): every seed is the same run
    regular = load_scenario("case1").with_overrides({"waves": {"spectrum": "regular", "Hs": 6.0, "Tp": 12.0}})
    with pytest.raises(ValueError, match="waves.spectrum = regular has no random phases, so every seed"):
        expand(regular, [1, 2])
    free = load_scenario("case1").with_overrides({"run": {"forcing": "none"}})
    with pytest.raises(ValueError, match="run.forcing = none applies no sea, so every seed"):
        expand(free, [1, 2])
    with pytest.raises(ValueError, match="every sea state would be the same run"):
        expand(free, [1], [6.0, 9.0])
    assert len(expand(regular, [1])) == len(expand(free, [1])) == 1


def test_an_ensemble_with_nothing_to_analyse_is_refused_before_it_runs_and_an_empty_window_gives_no_error(tmp_path):
    """20 s records with a 20 s ramp once ran, then failed with "error: blocks_mpm_0s"; a window too short
    for any extreme sample (a cut at 9.9 s of 10 s) gave the same error after the runs."""
    from orchestrator.campaigns.ensemble import expand, run_ensemble
    reals = expand(load_scenario("case1").with_overrides({"run": {"duration": 20.0}}), [1])
    with pytest.raises(ValueError, match=r"ramps in over waves.ramp_time = 20 s, so no part of the records lies past"):
        run_ensemble(reals, tmp_path / "e", log=lambda *_: None)
    with pytest.raises(ValueError, match=r"--transient 25.0: must be in \[0, duration = 20\) s"):
        run_ensemble(reals, tmp_path / "e", transient=25.0, log=lambda *_: None)
    assert not (tmp_path / "e").exists()
    # a window of 0.1 s (20 rows at 0.5 s, cut at 9.9 s): no record gives an extreme sample
    x = np.sin(np.arange(21) * 0.3)
    row = _row(tmp_path, 0, x, False, {"transient_s": 9.9, "block_s": 230.0, "version": 0})
    (ens,) = ensemble_statistics([row], 0.1)
    assert ens["n_failed"] == 0
    lines = extremes_table([ens], (10800.0,))
    assert lines and not any("slack" in ln for ln in lines)


def test_a_summary_row_records_the_sea_as_applied(tmp_path):
    """summary.csv gave the Tp and gamma given (0 and 0), not those applied: now the resolved ones beside them."""
    from fmus.waves.spectra import PiersonMoskowitz, dnv_gamma
    t = np.arange(0.0, 60.0, DT)
    _write_run(tmp_path / "j", t, np.sin(t), 5e7 + 1e6 * np.sin(t))
    sc = load_scenario("case1").with_overrides({"waves": {"spectrum": "jonswap", "Tp": 0.0, "gamma": 0.0, "Hs": 6.0}})
    res = SimpleNamespace(status="completed", message="", end_time=float(t[-1]), wall_time=1.0)
    row = _summarise(sc, "j", tmp_path / "j", res, {"transient_s": 20.0, "block_s": 10.0, "version": 0})
    tp = 2 * math.pi / PiersonMoskowitz(6.0).peak_frequency
    assert (row["Tp_s"], row["spectrum"]) == (0.0, "jonswap")
    assert row["applied_Tp_s"] == pytest.approx(tp) and row["applied_gamma"] == pytest.approx(dnv_gamma(6.0, tp))
    assert row["applied_Hs_m"] == 6.0 and row["applied_peak_frequency_Hz"] == pytest.approx(1 / tp)
    from orchestrator.campaigns.ensemble import SUMMARY_COLUMNS
    assert {"spectrum", "applied_Tp_s", "applied_gamma"} <= set(SUMMARY_COLUMNS)
