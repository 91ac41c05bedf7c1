"""Spectra and statistics of response time series: Welch PSDs, peaks, moments, significant response.

Plain numpy/scipy on uniformly sampled series (the ``timeseries.csv`` of a
run); nothing here knows of FMUs or scenarios.

Conventions (those of ocean engineering, as in MHKiT and OrcaFlex):

* PSDs are one-sided, in unit^2/Hz, so that the integral over f >= 0 is the
  variance: ``m0 = int S(f) df = std^2``.
* Welch's method (scipy.signal.welch): Hann window, segments of
  ``segment_s`` seconds with 50 % overlap, each detrended by its mean. The
  frequency resolution is ``1 / segment_s`` Hz; a record shorter than one
  segment is taken as a single segment (a windowed periodogram).
* What it does not give: the variance below about ``1 / segment_s`` Hz,
  which each segment's mean removes and the window smears. A slow mode near
  that frequency loses part of its variance and its peak moves by a bin when
  the segment changes (issue 17: 100 s segments kept 0.82-0.86 of Case 1's
  surge variance, whose pendulum mode is at 0.023 Hz).
  :func:`psd_segment` chooses a segment of several slowest periods, and
  :attr:`Psd.variance` against the series' own variance says what was kept
  (``variance_fraction`` of :class:`ResponseStatistics`).
* The significant response is ``4 sqrt(m0)``, the double amplitude defined as
  the significant wave height is (``Hs = 4 sqrt(m0)``); the significant
  amplitude is half of it.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy import signal

__all__ = ["Psd", "welch_psd", "peak_frequencies", "ResponseStatistics", "response_statistics",
           "sampling_interval", "psd_segment", "PSD_PERIODS"]

PSD_PERIODS = 8.0
"""A segment spans this many periods of the slowest mode: its peak then lies in the eighth bin, and
little variance is lost below the first bin (Case 1, 20 runs of 600 s averaged: the PSD holds 1.00
of the surge variance with 354 s segments, 0.95 with 100 s; a drift below 0.01 Hz loses more,
tests/test_extreme_estimates.py)."""


def psd_segment(window_s: float, slowest_period_s: float, periods: float = PSD_PERIODS,
                minimum_s: float = 100.0) -> float:
    """The Welch segment [s] for a record of ``window_s`` seconds whose slowest mode has the period
    ``slowest_period_s``: ``periods`` of that period and at least ``minimum_s``, but no longer than the
    record (then one segment, a windowed periodogram)."""
    want = max(minimum_s, periods * slowest_period_s) if slowest_period_s > 0 else minimum_s
    return float(min(window_s, want))


def sampling_interval(t: np.ndarray, rtol: float = 1e-6) -> float:
    """The uniform sampling interval of ``t`` [s]; a ValueError if the samples are not uniform."""
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        raise ValueError(f"a time series needs at least 2 samples, got {t.size}")
    d = np.diff(t)
    dt = float(np.median(d))
    if dt <= 0 or np.max(np.abs(d - dt)) > rtol * max(dt, 1.0) + 1e-9:
        raise ValueError(f"time series not uniformly sampled: steps from {d.min():.6g} s to {d.max():.6g} s")
    return dt


@dataclass
class Psd:
    """A one-sided power spectral density: ``f`` [Hz], ``S`` [unit^2/Hz], the resolution ``df`` [Hz] and
    the segment length [s] and count it was estimated with."""
    f: np.ndarray
    S: np.ndarray
    df: float
    segment_s: float
    n_segments: int

    @property
    def variance(self) -> float:
        """The zeroth moment, int S df."""
        return float(np.sum(self.S) * self.df)

    @property
    def peak(self) -> float:
        """Frequency of the largest ordinate [Hz] (excluding f = 0)."""
        return float(self.f[1:][np.argmax(self.S[1:])]) if self.f.size > 1 else 0.0


def welch_psd(x, dt: float, segment_s: float = 100.0, overlap: float = 0.5) -> Psd:
    """Welch PSD of ``x`` sampled every ``dt`` [s] with Hann segments of ``segment_s`` [s]."""
    x = np.asarray(x, dtype=float)
    if not (dt > 0):
        raise ValueError(f"dt = {dt!r}: the sampling interval must be > 0 s")
    if not (segment_s > 0):
        raise ValueError(f"segment_s = {segment_s!r}: the segment length must be > 0 s")
    if not (0.0 <= overlap < 1.0):
        raise ValueError(f"overlap = {overlap!r}: must be in [0, 1)")
    if x.size < 8:
        raise ValueError(f"a PSD needs at least 8 samples, got {x.size}")
    nper = min(x.size, max(8, int(round(segment_s / dt))))
    nover = int(round(overlap * nper))
    f, S = signal.welch(x, fs=1.0 / dt, window="hann", nperseg=nper, noverlap=nover, detrend="constant",
                        scaling="density", return_onesided=True)
    n_seg = 1 + (x.size - nper) // (nper - nover) if nper < x.size else 1
    return Psd(f=f, S=S, df=float(f[1] - f[0]), segment_s=nper * dt, n_segments=int(n_seg))


def peak_frequencies(psd: Psd, n: int = 4, min_prominence: float = 0.01, f_max: float | None = None,
                     f_min: float = 0.0) -> list[float]:
    """Frequencies [Hz] of up to ``n`` local maxima of the PSD in (f_min, f_max], largest first; a peak
    counts if its prominence is at least ``min_prominence`` of the largest ordinate in that band."""
    S = psd.S.copy()
    if f_max is not None:
        S[psd.f > f_max] = 0.0
    S[psd.f <= f_min] = 0.0
    S[0] = 0.0
    if not np.any(S > 0):
        return []
    idx, props = signal.find_peaks(S, prominence=min_prominence * S.max())
    order = np.argsort(S[idx])[::-1][:n]
    return [float(psd.f[idx[i]]) for i in order]


@dataclass
class ResponseStatistics:
    """Statistics of one response series (units those of the series)."""
    mean: float
    std: float
    minimum: float
    maximum: float
    max_abs_deviation: float      # max |x - mean|
    significant_response: float   # 4 std: double amplitude, as Hs = 4 sqrt(m0)
    peak_frequency_hz: float
    zero_upcrossing_period_s: float
    psd_segment_s: float          # the Welch segment the peak was taken from
    variance_fraction: float      # the PSD's integral over the variance: what the PSD's bins hold

    def as_dict(self) -> dict:
        return asdict(self)


def response_statistics(x, dt: float, segment_s: float = 100.0) -> ResponseStatistics:
    """Mean, standard deviation, extremes, significant response, spectral peak and mean zero-upcrossing
    period (about the mean) of ``x`` sampled every ``dt`` [s]."""
    x = np.asarray(x, dtype=float)
    if x.size < 2:
        raise ValueError(f"statistics need at least 2 samples, got {x.size}")
    mean = float(np.mean(x))
    std = float(np.std(x))
    dev = x - mean
    up = np.count_nonzero((dev[:-1] < 0) & (dev[1:] >= 0))
    Tz = (x.size - 1) * dt / up if up else math.inf
    psd = welch_psd(x, dt, segment_s) if x.size >= 8 else None
    return ResponseStatistics(mean=mean, std=std, minimum=float(x.min()), maximum=float(x.max()),
                              max_abs_deviation=float(np.max(np.abs(dev))), significant_response=4.0 * std,
                              peak_frequency_hz=psd.peak if psd else 0.0, zero_upcrossing_period_s=float(Tz),
                              psd_segment_s=psd.segment_s if psd else math.nan,
                              variance_fraction=psd.variance / std ** 2 if psd and std > 0 else math.nan)
