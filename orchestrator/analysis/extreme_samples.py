"""What one record gives the extreme-value estimates: its maximum, its block maxima, its declustered
cycle peaks and its moments, with the values a failed record only bounds from below flagged as
censored.

A record that failed (the model stopped at a slack tendon or a flooded hull) still has its complete
blocks and cycles; the block and the cycle it failed in are kept as lower bounds: the response would
have reached at least the value it had reached. Dropping them biases the maxima low (issue 17: 15.8 m
from the survivors against 18.4 m from all, 18.6 m true).

Minima (the tendon's least tension) are the maxima of the negated series; :func:`extreme_sample`
takes the sign.
"""
from __future__ import annotations

import math

import numpy as np

from orchestrator.analysis.peaks_over_threshold import cycle_peaks

__all__ = ["extreme_sample", "censored_at_failure", "block_length", "BLOCK_PERIODS", "MIN_BLOCK_S"]

BLOCK_PERIODS = 2.5
"""Blocks span this many periods of the slowest mode, so that neighbouring blocks' maxima are nearly
independent (the slow surge of Case 1, 44 s, decorrelates over a few periods at its damping)."""
MIN_BLOCK_S = 60.0
"""And at least this long [s], so that a block holds several wave-frequency cycles."""


def block_length(slowest_period_s: float) -> float:
    """The default block [s]: :data:`BLOCK_PERIODS` slowest periods, at least :data:`MIN_BLOCK_S`,
    rounded up to 10 s (Case 1: 120 s; Case 2: 280 s)."""
    return float(10.0 * math.ceil(max(MIN_BLOCK_S, BLOCK_PERIODS * slowest_period_s) / 10.0))


def extreme_sample(x, dt: float, block_s: float, failed: bool = False, sign: float = 1.0) -> dict:
    """The extreme-value data of ``sign * x`` sampled every ``dt`` [s], JSON-ready:

    ``maximum`` and ``maximum_censored`` (the record's largest value; a lower bound if ``failed``),
    ``blocks`` (maxima of successive blocks of ``block_s`` seconds; a failed record adds its last,
    incomplete block) and ``blocks_censored_last``, ``peaks`` (one per mean up-crossing cycle) and
    ``peaks_censored_last``, and ``mean``, ``std``, ``tz_s`` (mean zero-up-crossing period about the mean)
    and ``window_s`` (the record's length).
    """
    y = sign * np.asarray(x, dtype=float)
    n = y.size
    out = {"sign": float(sign), "window_s": float((n - 1) * dt) if n else 0.0, "block_s": float(block_s),
           "maximum": math.nan, "maximum_censored": bool(failed), "blocks": [], "blocks_censored_last": False,
           "peaks": [], "peaks_censored_last": False, "mean": math.nan, "std": math.nan, "tz_s": math.nan}
    if n < 3:
        return out
    out["maximum"] = float(y.max())
    mean, std = float(y.mean()), float(y.std())
    dev = y - mean
    ups = int(np.count_nonzero((dev[:-1] < 0) & (dev[1:] >= 0)))
    out.update(mean=mean, std=std, tz_s=(n - 1) * dt / ups if ups else math.nan)
    nb = max(1, int(round(block_s / dt)))
    k = n // nb
    blocks = list(y[: k * nb].reshape(k, nb).max(axis=1)) if k else []
    if failed and n - k * nb > 0:
        blocks.append(float(y[k * nb:].max()))
    out["blocks_censored_last"] = bool(failed and blocks)
    out["blocks"] = [float(b) for b in blocks]
    peaks, cens = cycle_peaks(y, censor_last=failed)
    out["peaks"] = [float(p) for p in peaks]
    out["peaks_censored_last"] = bool(cens and peaks.size > 0)
    return out


def censored_at_failure(value: float, block_s: float, sign: float = 1.0) -> dict:
    """The extreme-value data of a record that failed before its analysed window began: one censored
    observation, ``sign * value`` (the response when the run failed), as its maximum, its one block and
    its one cycle peak. Its maximum over the window would have passed the value it failed at (a slack
    tendon's tension, a flooded hull's surge), so it enters every likelihood as a lower bound instead of
    being dropped; its moments are unknown (NaN), so Rice leaves it out."""
    v = float(sign * value)
    return {"sign": float(sign), "window_s": 0.0, "block_s": float(block_s), "maximum": v, "maximum_censored": True,
            "blocks": [v], "blocks_censored_last": True, "peaks": [v], "peaks_censored_last": True,
            "mean": math.nan, "std": math.nan, "tz_s": math.nan, "before_window": True}
