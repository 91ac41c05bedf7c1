"""Welch PSDs and response statistics against signals whose answers are known in closed form."""
import math

import numpy as np
import pytest

from orchestrator.analysis.response_statistics import (peak_frequencies, response_statistics, sampling_interval,
                                              welch_psd)


def test_sinusoid_psd_peaks_at_its_frequency_and_integrates_to_its_variance():
    dt, T, A, f0 = 0.1, 1000.0, 2.0, 0.23
    t = np.arange(0, T, dt)
    x = A * np.sin(2 * math.pi * f0 * t + 0.3)
    p = welch_psd(x, dt, segment_s=100.0)
    assert p.df == pytest.approx(0.01)
    # the peak lies in the bin nearest f0 (Hann main lobe: within one bin)
    assert abs(p.peak - f0) <= p.df
    # Parseval: int S df = A^2 / 2, to the Hann window's scalloping and leakage (well under 1 %)
    assert p.variance == pytest.approx(A * A / 2, rel=0.01)
    # 19 segments of 1000 samples with 50 % overlap
    assert p.n_segments == 19


def test_two_sinusoids_give_two_peaks_largest_first():
    dt = 0.05
    t = np.arange(0, 800, dt)
    x = 1.0 * np.sin(2 * math.pi * 0.12 * t) + 0.4 * np.sin(2 * math.pi * 0.31 * t)
    p = welch_psd(x, dt, segment_s=200.0)
    peaks = peak_frequencies(p, n=2)
    assert peaks[0] == pytest.approx(0.12, abs=p.df)
    assert peaks[1] == pytest.approx(0.31, abs=p.df)


def test_white_noise_psd_is_flat_at_its_variance_over_the_nyquist_band():
    rng = np.random.default_rng(7)
    dt, sigma = 0.1, 1.5
    x = rng.normal(0.0, sigma, 200_000)
    p = welch_psd(x, dt, segment_s=50.0)
    level = sigma**2 / (0.5 / dt)           # one-sided: variance spread over 0..Nyquist
    inner = p.S[1:-1]
    # about 800 averaged segments: each bin's estimate scatters by ~1/sqrt(800 * 1.9) = 2.6 %; the mean
    # over 250 bins by much less
    assert np.mean(inner) == pytest.approx(level, rel=0.01)
    assert np.std(inner) / level < 0.05
    assert p.variance == pytest.approx(sigma**2, rel=0.01)


def test_statistics_of_a_sinusoid_on_an_offset():
    dt, A, f0, c = 0.01, 3.0, 0.5, 1.25
    t = np.arange(0, 200, dt)
    x = c + A * np.cos(2 * math.pi * f0 * t)
    s = response_statistics(x, dt, segment_s=50.0)
    assert s.mean == pytest.approx(c, abs=1e-9)
    assert s.std == pytest.approx(A / math.sqrt(2), rel=1e-6)
    assert s.significant_response == pytest.approx(4 * A / math.sqrt(2), rel=1e-6)
    assert s.maximum == pytest.approx(c + A, rel=1e-9)
    assert s.minimum == pytest.approx(c - A, rel=1e-6)
    assert s.max_abs_deviation == pytest.approx(A, rel=1e-6)
    # 100 periods in 200 s
    assert s.zero_upcrossing_period_s == pytest.approx(1 / f0, rel=0.011)
    assert s.peak_frequency_hz == pytest.approx(f0, abs=0.02)


def test_gaussian_noise_statistics():
    rng = np.random.default_rng(3)
    x = rng.normal(0.4, 2.0, 100_000)
    s = response_statistics(x, 0.1)
    # standard errors: 2 / sqrt(1e5) = 0.0063 for the mean, 2 / sqrt(2e5) = 0.0045 for the std
    assert s.mean == pytest.approx(0.4, abs=0.03)
    assert s.std == pytest.approx(2.0, abs=0.02)
    assert s.significant_response == pytest.approx(8.0, abs=0.08)


def test_bad_input_names_the_problem():
    with pytest.raises(ValueError, match="segment"):
        welch_psd(np.zeros(100), 0.1, segment_s=0.0)
    with pytest.raises(ValueError, match="sampling interval"):
        welch_psd(np.zeros(100), 0.0)
    with pytest.raises(ValueError, match="not uniformly sampled"):
        sampling_interval(np.array([0.0, 0.1, 0.3]))
