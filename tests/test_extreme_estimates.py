"""The four extreme-value estimates of an ensemble (orchestrator/analysis/extreme_estimates.py) against
a response whose 3-hour maxima are known by brute force; censored failures; the records' peaks and
blocks; the Pareto fit's interval; the sign of a minimum; the PSD segment rule.

The Gaussian response: a slow mode at 44 s (Case 1's pendulum surge) with 10 % damping under a
broad load, plus a wave-frequency band at 0.08 Hz, sampled at 0.5 s. Records are drawn by random
Fourier coefficients (exactly Gaussian, stationary, periodic over the record)."""
import math

import numpy as np
import pytest

from orchestrator.analysis.block_maxima import gev_mpm
from orchestrator.analysis.extreme_estimates import METHODS, extreme_estimates
from orchestrator.analysis.extreme_samples import block_length, extreme_sample
from orchestrator.analysis.extremes import gumbel_fit, gumbel_ml, mpm_interval
from orchestrator.analysis.peaks_over_threshold import cycle_peaks, gpd_fit, pot_mpm, return_level
from orchestrator.analysis.response_statistics import psd_segment, response_statistics

DT = 0.5
D = 10800.0


def spectrum(f):
    fn, zeta = 1 / 44, 0.1
    h2 = 1 / ((1 - (f / fn) ** 2) ** 2 + (2 * zeta * f / fn) ** 2)
    S = 0.3 * h2 + 4.0 * np.exp(-((f - 0.08) / 0.02) ** 2)
    S[0] = 0.0
    return S


def records(n, T, rng, mean=3.0):
    N = int(round(T / DT))
    f = np.fft.rfftfreq(N, DT)
    a = np.sqrt(spectrum(f) * f[1]) * N / 2        # each bin holds S df of the variance (E|X|^2 = N^2 S df / 2)
    X = (rng.normal(size=(n, f.size)) + 1j * rng.normal(size=(n, f.size))) * a
    return mean + np.fft.irfft(X, n=N, axis=1)


@pytest.fixture(scope="module")
def truth():
    """The 3-hour MPM, the mode of the 3-hour maximum's law, from 400 3-hour records: its Gumbel
    location, with its standard error (1.1 scale / sqrt(400), about 0.007)."""
    rng = np.random.default_rng(1)
    maxima = np.concatenate([records(100, D, rng).max(axis=1) for _ in range(4)])
    loc, scale = gumbel_ml(maxima)
    return float(loc), float(scale) * 1.1 / math.sqrt(maxima.size)


def test_each_method_predicts_the_3_hour_mpm_of_a_gaussian_response_from_20_runs_of_600_s(truth):
    """40 ensembles of 20 runs of 600 s, blocks of 120 s (2.7 slow periods).

    Each method's mean lies within 3 standard errors (of the 40 ensembles' mean and of the truth) plus
    2 % of the MPM's height above the mean level of the true MPM. The 2 % allow for the asymptotic
    laws' own bias at finite blocks and thresholds: peaks over threshold measured -1.5 % over 150
    ensembles (the Pareto shape fitted at the threshold is more negative than further out). A Gumbel
    fit of the same 120 s blocks, the first choice, fails this: +10 % of the height.

    Each 95 % interval covers the truth in at least 80 % of the ensembles. Peaks over threshold
    measured 87-89 % over 150 ensembles: neighbouring cycles of the slow mode are not independent,
    which the likelihood takes them to be; the others 95-98 %."""
    true, se_true = truth
    rng = np.random.default_rng(7)
    est = {m: [] for m in METHODS}
    cover = {m: [] for m in METHODS}
    gumbel_blocks = []
    for _ in range(40):
        samples = [extreme_sample(r, DT, 120.0) for r in records(20, 600.0, rng)]
        e = extreme_estimates(samples, [D])
        for m in METHODS:
            k = f"{m}_mpm_{D:g}s"
            est[m].append(e[k])
            cover[m].append(e[f"{k}_ci_lo"] <= true <= e[f"{k}_ci_hi"])
        blocks = np.concatenate([s["blocks"] for s in samples])
        gumbel_blocks.append(mpm_interval(blocks, D / 120.0)["mpm"])
    for m in METHODS:
        x = np.asarray(est[m])
        se = math.hypot(x.std(ddof=1) / math.sqrt(x.size), se_true)
        assert abs(x.mean() - true) < 3 * se + 0.02 * (true - 3.0), (m, x.mean(), true, se)
        assert np.mean(cover[m]) >= 0.80, (m, np.mean(cover[m]))
    g = np.asarray(gumbel_blocks)
    assert g.mean() - true > 3 * math.hypot(g.std(ddof=1) / math.sqrt(g.size), se_true) + 0.02 * (true - 3.0)


def test_failed_runs_censored_remove_the_bias_that_dropping_them_gives():
    """Maxima Gumbel(10, 2) of 40 runs; a run whose maximum would pass 13 (about 1 in 6) fails there
    and records 13. Dropping the failed runs biases the MPM over 20 runs low; keeping them as
    censored at 13 does not (300 ensembles: bias within 3 standard errors)."""
    rng = np.random.default_rng(5)
    true = 10.0 + 2.0 * math.log(20.0)
    drop, cens = [], []
    for _ in range(300):
        x = rng.gumbel(10.0, 2.0, size=40)
        failed = x > 13.0
        seen = np.where(failed, 13.0, x)
        drop.append(mpm_interval(seen[~failed], 20.0)["mpm"])
        r = mpm_interval(seen, 20.0, censored=failed)
        cens.append(r["mpm"])
        assert r["n_censored"] == int(failed.sum())
    drop, cens = np.asarray(drop), np.asarray(cens)
    assert abs(cens.mean() - true) < 3 * cens.std(ddof=1) / math.sqrt(cens.size)
    assert true - drop.mean() > 10 * drop.std(ddof=1) / math.sqrt(drop.size)
    # the censored fit is scipy-free ML: it equals the uncensored one when nothing is censored
    x = rng.gumbel(5.0, 1.0, size=30)
    a, b = gumbel_fit(x), gumbel_fit(x, np.zeros(30, bool))
    assert (a["loc"], a["scale"]) == (b["loc"], b["scale"])


def test_peaks_and_blocks_of_a_record_and_of_a_failed_one():
    t = np.arange(0.0, 95.0, 0.1)
    x = 1.0 + 2.0 * np.sin(2 * np.pi * t / 10.0 + 0.3)
    peaks, cens = cycle_peaks(x)
    # one peak per complete cycle between up-crossings of the mean (at 9.5 s, 19.5 s, ... 89.5 s): 8
    assert peaks.size == 8 and not cens and np.allclose(peaks, 3.0, atol=2e-3)
    s = extreme_sample(x, 0.1, 30.0)
    assert len(s["blocks"]) == 3 and not s["blocks_censored_last"] and not s["maximum_censored"]
    assert s["tz_s"] == pytest.approx(10.0, rel=0.06)
    f = extreme_sample(x, 0.1, 30.0, failed=True)
    # the incomplete block and cycle are kept, flagged as lower bounds
    assert len(f["blocks"]) == 4 and f["blocks_censored_last"] and f["maximum_censored"]
    assert len(f["peaks"]) == 9 and f["peaks_censored_last"]
    m = extreme_sample(x, 0.1, 30.0, sign=-1.0)
    assert m["maximum"] == pytest.approx(1.0, abs=2e-3)        # the least value, negated: -(1 - 2)


def test_the_pareto_fit_recovers_its_law_and_its_interval_covers():
    """300 samples of 200 excesses from a Pareto law (sigma 1, xi -0.2) at 0.05 exceedances per
    second: the return level over 3 hours, from the profile likelihood, is covered 95 % within
    4 points (the simulation's standard error is 1.3 points)."""
    from scipy import stats
    rng = np.random.default_rng(11)
    sigma, xi, rate = 1.0, -0.2, 0.05
    true = return_level(0.0, sigma, xi, rate * D)
    xis, covered = [], []
    for _ in range(300):
        z = stats.genpareto.rvs(xi, scale=sigma, size=200, random_state=rng)
        s, x, _ = gpd_fit(z)
        xis.append(x)
        # peaks = threshold 0 + excesses; with quantile 0 every peak above the threshold counts
        p = pot_mpm(np.concatenate([[0.0], z]), [D], z.size / rate, quantile=0.0)
        _, lo, hi = p["levels"][D]
        covered.append(lo <= true <= hi)
    assert np.mean(xis) == pytest.approx(xi, abs=3 * 0.8 / math.sqrt(200) / math.sqrt(300) + 0.02)
    assert np.mean(covered) == pytest.approx(0.95, abs=0.04)


def test_a_minimum_is_the_maximum_of_the_negated_series_given_back_in_its_sign():
    rng = np.random.default_rng(2)
    recs = records(20, 600.0, rng, mean=50.0)
    lo = extreme_estimates([extreme_sample(r, DT, 120.0, sign=-1.0) for r in recs], [D])
    hi = extreme_estimates([extreme_sample(-r, DT, 120.0) for r in recs], [D])
    for m in METHODS:
        k = f"{m}_mpm_{D:g}s"
        assert lo[k] == pytest.approx(-hi[k], rel=1e-9)
        assert lo[f"{k}_ci_lo"] == pytest.approx(-hi[f"{k}_ci_hi"], rel=1e-9)
        assert lo[f"{k}_ci_lo"] < lo[k] < lo[f"{k}_ci_hi"]


def test_the_block_mpm_refuses_fewer_than_ten_maxima_and_flags_the_extrapolation():
    rng = np.random.default_rng(4)
    assert math.isnan(gev_mpm(rng.gumbel(size=9), 10.0)["mpm"])
    samples = [extreme_sample(r, DT, 120.0) for r in records(2, 600.0, rng)]
    e = extreme_estimates(samples, [600.0, D])
    assert "too few maxima" in e[f"runs_mpm_{D:g}s_flag"] and "extrapolated" in e[f"blocks_mpm_{D:g}s_flag"]
    assert e[f"blocks_mpm_{D:g}s_extrapolation"] == pytest.approx(90.0)


def test_the_psd_segment_spans_the_slow_mode_and_keeps_its_variance():
    """A 3-hour record of the Gaussian response plus a slow drift (a Lorentzian below 0.01 Hz) that
    puts 47 % of the variance below 0.02 Hz (more than Case 1's surge, with 16 %, holds: a harder
    case): 100 s segments keep 80 % of the variance, 8 slow periods (352 s) at least 90 %."""
    N = int(round(D / DT))
    f = np.fft.rfftfreq(N, DT)
    S = spectrum(f) + 20.0 / (1 + (f / 0.01) ** 2)
    S[0] = 0.0
    rng = np.random.default_rng(3)
    x = np.fft.irfft((rng.normal(size=f.size) + 1j * rng.normal(size=f.size)) * np.sqrt(S * f[1]) * N / 2, n=N)
    assert psd_segment(10800.0, 44.0) == pytest.approx(352.0)
    assert psd_segment(300.0, 44.0) == 300.0 and psd_segment(10800.0, 5.0) == 100.0
    short = response_statistics(x, DT, 100.0).variance_fraction
    chosen = response_statistics(x, DT, psd_segment(D, 44.0)).variance_fraction
    assert chosen >= 0.90 and short < chosen - 0.1
    assert block_length(44.25) == 120.0 and block_length(108.07) == 280.0 and block_length(5.0) == 60.0


def _first_failure(r, level):
    over = np.flatnonzero(r > level)
    return (r[: over[0] + 1], True) if over.size else (r, False)


def test_censoring_on_a_drag_like_response_errs_on_the_safe_side_and_is_flagged():
    """The drag-like response x + 0.15 x |x| (x the Gaussian process above) has a heavier tail than
    Gumbel. Runs fail when they first pass a level; their maxima enter censored at that level. The runs'
    Gumbel MPM over 20 windows, 150 ensembles of 20 runs at each share failing:

    * censored, it over-corrects (measured +3.5 % at 10 % failing, +4.2 % at 30 %): never below the truth
      beyond 3 standard errors, and at most 8 % above it;
    * dropping the failed runs instead errs on the unsafe side (measured -3.7 % and -13 %): below the
      truth by more than 3 standard errors at 30 %;
    * with 30 % failing every estimate carries the flags ``heavily censored`` and ``model limit within D``
      (a failure within D is then more likely than not); a calm ensemble carries neither."""
    rng = np.random.default_rng(12)
    drag = lambda x: x + 0.15 * x * np.abs(x)                 # noqa: E731
    ratio = 20.0
    window_max = np.concatenate([drag(records(200, 600.0, rng, mean=0.0)).max(axis=1) for _ in range(4)])
    long_max = np.concatenate([drag(records(100, 600.0 * ratio, rng, mean=0.0)).max(axis=1) for _ in range(4)])
    loc, scale = gumbel_ml(long_max)
    true, se_true = float(loc), 1.1 * float(scale) / math.sqrt(long_max.size)
    for share in (0.1, 0.3):
        level = float(np.quantile(window_max, 1.0 - share))
        cens, drop = [], []
        for _ in range(150):
            m = drag(records(20, 600.0, rng, mean=0.0)).max(axis=1)
            failed = m > level
            cens.append(mpm_interval(np.where(failed, level, m), ratio, censored=failed)["mpm"])
            drop.append(mpm_interval(m[~failed], ratio)["mpm"])
        cens, drop = np.asarray(cens), np.asarray(drop)
        se_c = math.hypot(cens.std(ddof=1) / math.sqrt(cens.size), se_true)
        assert cens.mean() - true > -3 * se_c, (share, cens.mean(), true)
        assert cens.mean() - true < 0.08 * true, (share, cens.mean(), true)
        if share == 0.3:
            drop = drop[np.isfinite(drop)]
            se_d = math.hypot(drop.std(ddof=1) / math.sqrt(drop.size), se_true)
            assert true - drop.mean() > 3 * se_d, (drop.mean(), true)
    level = float(np.quantile(window_max, 0.7))
    cut = [_first_failure(r, level) for r in drag(records(20, 600.0, rng, mean=0.0))]
    samples = [extreme_sample(r, DT, 120.0, failed=f) for r, f in cut]
    assert sum(f for _, f in cut) > 2
    e = extreme_estimates(samples, [600.0 * ratio])
    for m in METHODS:
        flag = e[f"{m}_mpm_{600.0 * ratio:g}s_flag"]
        assert "heavily censored" in flag and "model limit within D" in flag, (m, flag)
    calm = extreme_estimates([extreme_sample(r, DT, 120.0) for r in drag(records(20, 600.0, rng, mean=0.0))],
                             [600.0 * ratio])
    assert not any("censored" in calm[f"{m}_mpm_{600.0 * ratio:g}s_flag"] for m in METHODS)
