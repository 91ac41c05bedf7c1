"""The start-up transient found from the data (orchestrator/analysis/transient.py), on series whose
start-up is known.

Two generators: a narrow-band sea response over a mean that builds up as a slow free decay, and a
Gaussian process of a Case 1-like surge spectrum (the pendulum mode at 0.0114 Hz with 10 % damping,
16 % of the variance, beside a wave-frequency band at 0.075 Hz), drawn exactly by random Fourier
coefficients."""
import math

import numpy as np
import pytest

from orchestrator.analysis.transient import (BATCH_S, FAMILY_ALPHA, detect_transient, mser_truncation,
                                             seed_test_truncation)

T, DT, RAMP, TAU, MEAN = 1200.0, 0.5, 20.0, 40.0, 10.0


def _runs(n_runs, seed, tau=TAU):
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, T, DT)
    ramp = np.where(t < RAMP, 0.5 * (1 - np.cos(np.pi * t / RAMP)), 1.0)
    f = rng.uniform(0.05, 0.12, size=(n_runs, 40))            # a narrow-band sea response, std 3
    ph = rng.uniform(0, 2 * np.pi, size=(n_runs, 40))
    wave = 3.0 * np.sqrt(2 / 40) * np.cos(2 * np.pi * f[:, :, None] * t + ph[:, :, None]).sum(axis=1)
    return t, MEAN * (1 - np.exp(-t / tau)) + ramp * wave


def _surge_spectrum(f):
    """One-sided PSD [1/Hz] of unit variance: the pendulum resonance holds 16 %, the waves the rest."""
    fn, zeta, df = 0.0114, 0.1, f[1]
    h2 = 1 / ((1 - (f / fn) ** 2) ** 2 + (2 * zeta * f / fn) ** 2)
    w = np.exp(-((f - 0.075) / 0.02) ** 2)
    h2[0] = w[0] = 0.0
    return 0.16 * h2 / (h2.sum() * df) + 0.84 * w / (w.sum() * df)


def _surge_records(n, duration, seed):
    """``n`` stationary Gaussian records of unit variance, sampled every DT over ``duration``."""
    rng = np.random.default_rng(seed)
    N = int(round(duration / DT))
    f = np.fft.rfftfreq(N, DT)
    a = np.sqrt(_surge_spectrum(f) * f[1]) * N / 2      # each bin holds S df of the variance
    X = (rng.normal(size=(n, f.size)) + 1j * rng.normal(size=(n, f.size))) * a
    return np.arange(N) * DT, np.fft.irfft(X, n=N, axis=1)


def test_the_surge_generator_holds_its_spectrum_variance():
    _t, x = _surge_records(400, 600.0, 0)
    # the record variance's own scatter: the slow mode makes it about 0.1 per record
    assert x.var(axis=1).mean() == pytest.approx(1.0, abs=0.03)


def test_the_cut_lies_where_the_start_up_has_decayed_and_removes_its_bias():
    t, x = _runs(12, 1)
    est = detect_transient(t, {"surge": x}, ramp_time=RAMP)
    assert est.reliable
    # the mean's bias MEAN exp(-t / TAU) falls below the ensemble mean's standard error (about 0.1)
    # between 3 and 10 decay times
    assert 2 * TAU <= est.cut_s <= 10 * TAU, est
    window = t >= est.cut_s
    run_means = x[:, window].mean(axis=1)
    se = run_means.std(ddof=1) / np.sqrt(run_means.size)
    assert abs(run_means.mean() - MEAN) < 2.5 * se + 0.05
    naive = x[:, t >= RAMP].mean(axis=1)                      # the ramp alone as the cut
    assert MEAN - naive.mean() > 3 * se                       # what the detection is for


def test_200_surge_records_with_a_20_s_start_up_in_the_mean_are_cut_within_3_decay_times():
    """200 records of 600 s, a start-up of one standard deviation decaying over tau = 20 s. The true
    start-up ends where its bias, exp(-t / tau), falls below the standard error of the 200 records'
    mean over one batch (their batch means' scatter / sqrt(200)); the cut lies within 3 tau of it and
    never past half the record. Each record alone is never cut past half its length either, and a cut
    there is flagged."""
    tau = 20.0
    t, x = _surge_records(200, 600.0, 1)
    y = x - np.exp(-t / tau)
    est = detect_transient(t, {"surge": y}, ramp_time=0.0)
    nb = int(BATCH_S / DT)
    se = x[:, : x.shape[1] // nb * nb].reshape(200, -1, nb).mean(axis=2).std() / math.sqrt(200)
    true_end = tau * math.log(1.0 / se)
    assert est.cut_s <= 300.0
    assert abs(est.cut_s - true_end) <= 3 * tau, (est.cut_s, true_end)
    assert est.reliable
    alone = [detect_transient(t, {"surge": r}, ramp_time=0.0) for r in y]
    cuts = np.array([e.cut_s for e in alone])
    assert cuts.max() <= 300.0
    assert all(not e.reliable for e in alone if e.cut_s >= 300.0)
    assert any(e.cut_s >= 300.0 for e in alone)          # one record cannot tell a slow swing from a start-up


def test_a_start_up_in_the_variance_alone_is_found():
    """Mean constant, the variance ramping up over 150 s (its std as the square root of t / 150): the
    means show nothing, the squared deviations do, and the cut lies at or beyond 100 s (two thirds of
    the variance's ramp) on 200 records."""
    t, x = _surge_records(200, 600.0, 2)
    y = x * np.sqrt(np.clip(t / 150.0, 0.0, 1.0))
    est = detect_transient(t, {"pitch": y}, ramp_time=0.0)
    assert est.per_statistic["pitch"]["variance"] >= 100.0, est
    assert est.per_statistic["pitch"]["mean"] <= 30.0, est
    assert 100.0 <= est.cut_s <= 300.0
    assert "variance" in est.describe()


def test_stationary_ensembles_are_cut_past_the_ramp_no_more_often_than_the_test_level():
    """100 stationary ensembles of 20 records: the mean's cut lies past zero in at most 12 of them
    (the test's family-wise level is 5 %: 5 expected, 12 is its binomial 99.9 % bound)."""
    _t, x = _surge_records(2000, 600.0, 3)
    nb = int(BATCH_S / DT)
    cut = [seed_test_truncation(x[20 * j: 20 * (j + 1)], nb)[0] for j in range(100)]
    assert FAMILY_ALPHA == 0.05
    assert np.count_nonzero(cut) <= 12, np.count_nonzero(cut)


def test_a_stationary_record_is_cut_at_the_ramp_and_the_latest_series_decides():
    t, x = _runs(12, 2, tau=1e-6)
    est = detect_transient(t, {"surge": x}, ramp_time=RAMP)
    assert est.cut_s <= RAMP + 60.0
    t, slow = _runs(12, 3, tau=2 * TAU)
    both = detect_transient(t, {"fast": x, "slow": slow}, ramp_time=RAMP)
    assert both.cut_s == pytest.approx(max(both.per_series.values()), abs=1.0)
    assert both.per_series["slow"] > both.per_series["fast"]


def test_a_record_too_short_for_its_start_up_is_cut_at_half_and_flagged():
    t, x = _runs(4, 4, tau=400.0)                              # decays over the whole record
    est = detect_transient(t, {"surge": x}, ramp_time=RAMP)
    assert not est.reliable and est.at_bound == ("surge",)
    assert est.cut_s == pytest.approx(T / 2, abs=BATCH_S)
    assert "too short" in est.describe() and f"{2 * est.record_s:.0f} s" in est.describe()
    n, ok = mser_truncation(x.mean(axis=0), 20)
    assert not ok and n * DT == pytest.approx(T / 2, abs=BATCH_S)
