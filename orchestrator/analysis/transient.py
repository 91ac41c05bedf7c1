"""The end of a run's start-up transient, found from the data (MSER, the marginal standard error rule).

A run starts from rest; the sea ramps in over ``ramp_time`` and the slow modes (the pendulum surge)
take several of their decay times to forget the start. Statistics taken from a window that still
holds the start-up are biased (issue 17: the mean surge still rose by 30 % after a 20 s cut).

MSER (White 1997; White, Cobb and Spratt 2000) takes the batch means Y_1 ... Y_k of a series and the
truncation d that minimises the squared standard error of the mean of what is left,
``sum_{j > d} (Y_j - mean_{j > d} Y)^2 / (k - d)^2``: cutting more removes bias, but leaves fewer
batches. Several series (surge, pitch, tension) are cut at the latest of their points. The rule is
not trusted past half the record (the minimum there says the record is too short), and never gives
less than the ramp.

For an ensemble, the series are first averaged across realisations at each instant: the start-up is
common to every seed and the sea's fluctuation is not, so the average shows the transient clearly.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["TransientEstimate", "mser_truncation", "detect_transient"]


@dataclass(frozen=True)
class TransientEstimate:
    cut_s: float                  # the time from which the series are taken as stationary [s]
    per_series: dict              # {name: its own MSER point [s]}
    reliable: bool                # False when a series' minimum lies past half the record
    batch_s: float

    def describe(self) -> str:
        worst = max(self.per_series, key=self.per_series.get) if self.per_series else ""
        return (f"start-up transient ends at {self.cut_s:.0f} s (MSER on {self.batch_s:g} s batch means, latest "
                f"in {worst})" + ("" if self.reliable else "; the records are too short for the rule to be trusted"))


def mser_truncation(y, batch: int) -> tuple[int, bool]:
    """The MSER truncation of series ``y`` in samples (a multiple of ``batch``) and whether it lies
    within the first half of the record."""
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
    d = int(np.argmin(stat[: k - 2]))          # keep at least 2 batches
    return d * batch, d <= k // 2


def detect_transient(t, series: dict, ramp_time: float = 0.0, batch_s: float = 10.0) -> TransientEstimate:
    """Where the start-up of ``series`` ({name: samples at times ``t``}, each 1-D, or 2-D with one row
    per realisation, then averaged across them) ends [s]: the latest MSER point over the series, at
    least ``ramp_time``."""
    t = np.asarray(t, dtype=float)
    dt = float(np.median(np.diff(t)))
    batch = max(1, int(round(batch_s / dt)))
    per, reliable = {}, True
    for name, y in series.items():
        y = np.asarray(y, dtype=float)
        if y.ndim == 2:
            y = np.nanmean(y, axis=0)
        n, ok = mser_truncation(y, batch)
        per[name] = float(t[0] + n * dt)
        reliable &= ok
    cut = max([float(ramp_time), *per.values()]) if per else float(ramp_time)
    return TransientEstimate(cut_s=float(math.ceil(cut)), per_series=per, reliable=reliable, batch_s=batch * dt)
