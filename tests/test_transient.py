"""The start-up transient found from the data (orchestrator/analysis/transient.py), on series whose
start-up is known: a sea ramped in over 20 s over a mean that builds up as a slow free decay."""
import numpy as np
import pytest

from orchestrator.analysis.transient import detect_transient, mser_truncation

T, DT, RAMP, TAU, MEAN = 1200.0, 0.5, 20.0, 40.0, 10.0


def _runs(n_runs, seed, tau=TAU):
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, T, DT)
    ramp = np.where(t < RAMP, 0.5 * (1 - np.cos(np.pi * t / RAMP)), 1.0)
    f = rng.uniform(0.05, 0.12, size=(n_runs, 40))            # a narrow-band sea response, std 3
    ph = rng.uniform(0, 2 * np.pi, size=(n_runs, 40))
    wave = 3.0 * np.sqrt(2 / 40) * np.cos(2 * np.pi * f[:, :, None] * t + ph[:, :, None]).sum(axis=1)
    return t, MEAN * (1 - np.exp(-t / tau)) + ramp * wave


def test_the_cut_lies_where_the_start_up_has_decayed_and_removes_its_bias():
    t, x = _runs(12, 1)
    est = detect_transient(t, {"surge": x}, ramp_time=RAMP)
    assert est.reliable
    # the mean's bias MEAN exp(-t / TAU) falls below the ensemble mean's standard error (about 0.1)
    # between 3 and 10 decay times
    assert 3 * TAU <= est.cut_s <= 10 * TAU, est
    window = t >= est.cut_s
    run_means = x[:, window].mean(axis=1)
    se = run_means.std(ddof=1) / np.sqrt(run_means.size)
    assert abs(run_means.mean() - MEAN) < 2.5 * se + 0.05
    naive = x[:, t >= RAMP].mean(axis=1)                      # the ramp alone as the cut
    assert MEAN - naive.mean() > 3 * se                       # what the detection is for


def test_a_stationary_record_is_cut_at_the_ramp_and_the_latest_series_decides():
    t, x = _runs(12, 2, tau=1e-6)
    est = detect_transient(t, {"surge": x}, ramp_time=RAMP)
    assert est.cut_s <= RAMP + 60.0
    t, slow = _runs(12, 3, tau=2 * TAU)
    both = detect_transient(t, {"fast": x, "slow": slow}, ramp_time=RAMP)
    assert both.cut_s == pytest.approx(max(both.per_series.values()), abs=1.0)
    assert both.per_series["slow"] > both.per_series["fast"]


def test_a_record_too_short_for_its_start_up_is_flagged():
    t, x = _runs(4, 4, tau=400.0)                              # decays over the whole record
    assert not detect_transient(t, {"surge": x}, ramp_time=RAMP).reliable
    n, ok = mser_truncation(x.mean(axis=0), 20)
    assert not ok and n * DT > T / 2
