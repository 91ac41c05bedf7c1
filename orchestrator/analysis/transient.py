"""The end of a run's start-up transient, found from the data (MSER, the marginal standard error rule),
in the mean and in the variance.

A run starts from rest; the sea ramps in over ``ramp_time`` and the slow modes (the pendulum surge)
take several of their decay times to forget the start. Statistics taken from a window that still
holds the start-up are biased: a mean that is still building up, or a variance that is still below
its settled level (Case 2's pitch and tension hold 0.27-0.93 of it over the first 150 s).

MSER (White 1997; White, Cobb and Spratt 2000) takes the batch means Y_1 ... Y_k of a series and the
truncation d that minimises the squared standard error of the mean of what is left,
``sum_{j > d} (Y_j - mean_{j > d} Y)^2 / (k - d)^2``: cutting more removes bias, but leaves fewer
batches. As White's rule prescribes, d is searched over the first half of the batches only: near the
end the statistic falls for want of batches, not for want of bias (searched over the whole record,
38 % of 20-seed Case 1 ensembles were cut at 561-571 s of 600 s). A minimum at the half-way bound
says the record is too short to show the start-up's end: the cut is then that bound, flagged, and the
caller says so (the record length that would decide it is twice the present one).

Each series is searched twice: for a start-up in its mean, and for one in its variance, which the
means do not show (MSER on its squared deviations from its own level in the record's second half).
Several series (surge, pitch, tension) are cut at the latest of their points, never before the ramp.

For an ensemble, the start-up is common to every seed and the sea's fluctuation is not. The mean's
start-up is then found by a test across the seeds (:func:`seed_test_truncation`): each batch's
deviation from the second half's level, against the scatter of that deviation over the seeds, which
are independent where the batches of one record are not. MSER on the seed average, which takes its
batches for independent, cut stationary ensembles with a slow mode at up to 240 s of 600 s (20 seeds)
and 290 s (200 seeds); the test holds its 5 % false-cut rate by construction (tests/test_transient.py).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["TransientEstimate", "mser_truncation", "seed_test_truncation", "detect_transient", "BATCH_S",
           "MIN_SEEDS_FOR_TEST", "FAMILY_ALPHA"]

BATCH_S = 10.0
"""The batch length [s] of the batch means: a few wave periods, so that a batch mean averages the
wave-frequency motion out while the slow start-up stays visible."""
MIN_SEEDS_FOR_TEST = 5
"""From this many realisations on, the start-up of the mean is found by a test across them
(:func:`seed_test_truncation`); with fewer, by MSER on their average."""
FAMILY_ALPHA = 0.05
"""The chance that a stationary ensemble's mean is cut past its ramp for noise alone (all the batches
of the first half together, Bonferroni)."""


@dataclass(frozen=True)
class TransientEstimate:
    cut_s: float                  # the time from which the series are taken as stationary [s]
    per_series: dict              # {name: its own point [s], the later of mean and variance}
    reliable: bool                # False when a series' minimum lies at the half-way bound
    batch_s: float
    record_s: float = 0.0         # the records' length [s]
    per_statistic: dict = field(default_factory=dict)   # {name: {"mean": s, "variance": s}}
    at_bound: tuple = ()          # the series whose minimum lies at the half-way bound
    method: str = "MSER on the batch means"

    @property
    def bound_s(self) -> float:
        """The latest cut the rule may give: half the record [s]."""
        return 0.5 * self.record_s

    def describe(self) -> str:
        worst = max(self.per_series, key=self.per_series.get) if self.per_series else ""
        which = ""
        if worst in self.per_statistic:
            st = self.per_statistic[worst]
            which = " (its variance)" if st.get("variance", 0.0) > st.get("mean", 0.0) else " (its mean)"
        text = (f"start-up transient ends at {self.cut_s:.0f} s (the mean by {self.method}, the variance by "
                f"MSER on the squared deviations, {self.batch_s:g} s batches, searched over the first half of the "
                f"record; latest in {worst}{which})")
        if not self.reliable:
            text += (f"; in {', '.join(self.at_bound)} the minimum lies at the half-way bound ({self.bound_s:.0f} s): "
                     f"the records are too short to show where the start-up ends, so the cut is that bound; "
                     f"runs of at least {2 * self.record_s:.0f} s would decide it")
        return text


def mser_truncation(y, batch: int) -> tuple[int, bool]:
    """The MSER truncation of series ``y`` in samples (a multiple of ``batch``), searched over the first
    half of its batches, and whether it lies inside that half (False: at the bound, or fewer than 4
    batches)."""
    y = np.asarray(y, dtype=float)
    k = y.size // batch
    if k < 4:
        return 0, False
    means = y[: k * batch].reshape(k, batch).mean(axis=1)
    # sums from the end: sum and sum of squares of the batch means after each d
    s1 = np.cumsum(means[::-1])[::-1]
    s2 = np.cumsum((means ** 2)[::-1])[::-1]
    m = k - np.arange(k)                       # batches left after cutting d
    ssd = s2 - s1 ** 2 / m                     # sum of squared deviations of what is left
    stat = ssd / m ** 2
    half = k // 2
    d = int(np.argmin(stat[: half + 1]))
    return d * batch, d < half


def _squared_deviations(y: np.ndarray) -> np.ndarray:
    """Each row's squared deviation from its own mean over the record's second half, averaged over the
    rows: a series whose level is the variance, so that MSER on it finds a start-up in the variance."""
    y = np.atleast_2d(y)
    ref = np.nanmean(y[:, y.shape[1] // 2:], axis=1, keepdims=True)
    return np.nanmean((y - ref) ** 2, axis=0)


def seed_test_truncation(y, batch: int, alpha: float = FAMILY_ALPHA) -> tuple[int, bool]:
    """The truncation [samples] of realisations ``y`` (one row each) where their batch means stop
    differing from their own level in the second half of the record, tested across realisations.

    The seeds are independent where the batches of one record are not: a Student t test of each batch's
    mean deviation across the rows has its exact level whatever the record's autocorrelation, which
    MSER's within-record standard error does not (on an ensemble of 200 records with a slow mode MSER
    put the cut at 290 s of 600 s). The batches of the first half are tested at a family-wise level
    ``alpha`` (Bonferroni); the cut follows the last batch whose deviation is significant. Returns the
    cut and whether it lies inside the first half."""
    from scipy import stats
    y = np.atleast_2d(np.asarray(y, dtype=float))
    r, n = y.shape
    k = n // batch
    half = k // 2
    if k < 4 or r < MIN_SEEDS_FOR_TEST:
        return 0, False
    means = y[:, : k * batch].reshape(r, k, batch).mean(axis=2)
    dev = means[:, :half] - means[:, half:].mean(axis=1, keepdims=True)
    sd = dev.std(axis=0, ddof=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(sd > 0, dev.mean(axis=0) / (sd / math.sqrt(r)), 0.0)
    crit = float(stats.t.ppf(1.0 - alpha / (2 * half), r - 1))
    sig = np.flatnonzero(np.abs(t) > crit)
    d = int(sig[-1]) + 1 if sig.size else 0
    return d * batch, d < half


def detect_transient(t, series: dict, ramp_time: float = 0.0, batch_s: float = BATCH_S) -> TransientEstimate:
    """Where the start-up of ``series`` ({name: samples at times ``t``}, each 1-D, or 2-D with one row
    per realisation) ends [s]: the latest point over the series and over their mean and variance, at
    least ``ramp_time`` and at most half the record.

    The mean: with :data:`MIN_SEEDS_FOR_TEST` realisations or more, :func:`seed_test_truncation`;
    with fewer, MSER on their average. The variance: MSER on the averaged squared deviations."""
    t = np.asarray(t, dtype=float)
    dt = float(np.median(np.diff(t)))
    batch = max(1, int(round(batch_s / dt)))
    per, stats, bound, methods = {}, {}, [], set()
    for name, y in series.items():
        y = np.asarray(y, dtype=float)
        rows = np.atleast_2d(y)
        if rows.shape[0] >= MIN_SEEDS_FOR_TEST:
            n_mean, ok_mean = seed_test_truncation(rows, batch)
            methods.add("a t test across the realisations of the batch means")
        else:
            n_mean, ok_mean = mser_truncation(np.nanmean(rows, axis=0), batch)
            methods.add("MSER on the batch means")
        n_var, ok_var = mser_truncation(_squared_deviations(rows), batch)
        stats[name] = {"mean": round(float(t[0] + n_mean * dt), 6), "variance": round(float(t[0] + n_var * dt), 6)}
        per[name] = max(stats[name].values())
        if not (ok_mean and ok_var):
            bound.append(name)
    cut = max([float(ramp_time), *per.values()]) if per else float(ramp_time)
    # whole seconds, rounded up, but not past a sample time that float addition lifts by 1e-12
    return TransientEstimate(cut_s=float(math.ceil(cut - 1e-6)), per_series=per, reliable=not bound, batch_s=batch * dt,
                             record_s=float(t[-1] - t[0]) if t.size else 0.0, per_statistic=stats,
                             at_bound=tuple(bound), method=" and ".join(sorted(methods)))
