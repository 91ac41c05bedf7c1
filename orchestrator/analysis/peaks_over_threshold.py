"""Peaks over a threshold: declustered peaks, a generalised Pareto fit of their excesses, and the
level reached once on average in a duration D, with a profile-likelihood interval.

Declustering: one peak per cycle, the largest value between two successive up-crossings of the
record's mean. Neighbouring cycles of a narrow-banded response are nearly independent, and no two
peaks of one cycle are counted (the usual rule of offshore practice for wave-frequency response).

The excesses ``z = peak - u`` of the peaks above a threshold ``u`` follow, for ``u`` high enough, a
generalised Pareto law (Pickands 1975) with scale sigma and shape xi:
``P(Z > z) = (1 + xi z / sigma)^(-1/xi)`` (``exp(-z / sigma)`` at xi = 0). With ``lam`` exceedances
per second, the level exceeded once on average in D (the return level of D) is
``x_D = u + sigma / xi ((lam D)^xi - 1)``; for the many exceedances of a long D it is the most
probable maximum to within a fraction of sigma, and it is reported as the MPM of this method.

The interval is the profile likelihood's (Coles 2001, section 4.3.3): the x_D whose best likelihood,
over xi with sigma tied to x_D, lies within chi2(1) / 2 of the maximum. It is asymmetric, as the
uncertainty of an extrapolated level is, where a delta-method interval is not. xi is held in
[-0.5, 0.5]: below -0.5 the ML estimate is irregular (Smith 1985), above 0.5 the law has no
variance, and neither describes the response of a damped structure.

Peaks reached when a run failed enter as right-censored excesses, like the Gumbel fit's maxima.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from orchestrator.analysis.profile_likelihood import BIG, profile_interval

__all__ = ["cycle_peaks", "gpd_fit", "return_level", "pot_mpm", "POT_QUANTILE", "MIN_EXCEEDANCES", "XI_BOUNDS"]

POT_QUANTILE = 0.9
"""The threshold is this quantile of the pooled cycle peaks: a tenth of the cycles exceed it. On a
Gaussian response of a slow mode and wave-frequency motion (tests/test_extreme_estimates.py), 20
records of 600 s, the 95 % interval of the 3-hour level covered 85, 91, 93 and 96 % with the
quantile at 0.6, 0.7, 0.8 and 0.9 (80 ensembles each, one seed), and 87-89 % at 0.9 over 150
ensembles of another: lower thresholds hold peaks the Pareto law does not yet describe, and
neighbouring cycles' peaks are not independent, as the likelihood takes them to be."""
MIN_EXCEEDANCES = 30
"""Fewer excesses than this give no estimate (NaN): the shape would be a guess."""
XI_BOUNDS = (-0.5, 0.5)
_XI0 = 1e-6          # |xi| below this: the exponential limit, to avoid 0 / 0


def cycle_peaks(y, censor_last: bool = False) -> tuple[np.ndarray, bool]:
    """The declustered peaks of ``y``: the maximum between each pair of successive up-crossings of its
    mean. The incomplete cycle at the end counts only with ``censor_last`` (a run that failed: its last
    peak is a lower bound, returned last with the flag True)."""
    y = np.asarray(y, dtype=float)
    if y.size < 3:
        return np.empty(0), False
    dev = y - y.mean()
    up = np.flatnonzero((dev[:-1] < 0) & (dev[1:] >= 0)) + 1
    if up.size < 1:
        return np.empty(0), False
    peaks = np.maximum.reduceat(y, up)        # each from one up-crossing to the next (the last to the end)
    if censor_last:
        return peaks, True
    return peaks[:-1], False


def _xi_sigma(excess_level: float, xi: float, n_per_d: float) -> float:
    """sigma such that the return level of n_per_d exceedances is ``u + excess_level``."""
    if abs(xi) < _XI0:
        return excess_level / math.log(n_per_d)
    return excess_level * xi / (n_per_d ** xi - 1.0)


def _nll(sigma: float, xi: float, z: np.ndarray, zc: np.ndarray) -> float:
    if not (sigma > 0):
        return BIG
    if abs(xi) < _XI0:
        return float(z.size * math.log(sigma) + z.sum() / sigma + zc.sum() / sigma)
    a = 1.0 + xi * z / sigma
    ac = 1.0 + xi * zc / sigma
    if np.any(a <= 0) or np.any(ac <= 0):
        return BIG
    return float(z.size * math.log(sigma) + (1.0 + 1.0 / xi) * np.log(a).sum() + np.log(ac).sum() / xi)


def gpd_fit(excesses, censored=None) -> tuple[float, float, float]:
    """Maximum-likelihood (sigma, xi, negative log-likelihood) of the generalised Pareto law of the
    ``excesses`` (those flagged ``censored`` are lower bounds), xi in :data:`XI_BOUNDS`."""
    e = np.asarray(excesses, dtype=float)
    c = np.zeros(e.shape, bool) if censored is None else np.asarray(censored, dtype=bool)
    z, zc = e[~c], e[c]
    s0 = float(np.mean(e)) or 1.0

    def f(p):
        xi = min(max(p[1], XI_BOUNDS[0]), XI_BOUNDS[1])
        pen = 1e6 * (abs(p[1] - xi))          # a soft wall: Nelder-Mead has no bounds
        return _nll(s0 * math.exp(p[0]), xi, z, zc) + pen

    best = None
    for xi0 in (-0.2, 0.0, 0.2):
        r = optimize.minimize(f, (0.0, xi0), method="Nelder-Mead", options={"xatol": 1e-9, "fatol": 1e-10})
        if best is None or r.fun < best.fun:
            best = r
    xi = min(max(best.x[1], XI_BOUNDS[0]), XI_BOUNDS[1])
    return s0 * math.exp(best.x[0]), float(xi), float(best.fun)


def return_level(u: float, sigma: float, xi: float, n_per_d: float) -> float:
    """The level exceeded once on average in a duration holding ``n_per_d`` exceedances of ``u``."""
    if abs(xi) < _XI0:
        return u + sigma * math.log(n_per_d)
    return u + sigma / xi * (n_per_d ** xi - 1.0)


def _profile(excess_level: float, n_per_d: float, z, zc) -> float:
    """The smallest negative log-likelihood over xi with sigma tied to the return level."""
    r = optimize.minimize_scalar(lambda xi: _nll(_xi_sigma(excess_level, xi, n_per_d), xi, z, zc),
                                 bounds=XI_BOUNDS, method="bounded", options={"xatol": 1e-7})
    return float(r.fun)


def pot_mpm(peaks, durations, total_time: float, censored=None, level: float = 0.95,
            quantile: float = POT_QUANTILE) -> dict:
    """From the pooled cycle ``peaks`` of records of ``total_time`` seconds in all: the threshold (the
    ``quantile`` of the peaks), the Pareto fit of the excesses, and for each of ``durations`` [s] the
    return level with its profile-likelihood interval at ``level``. Returns ``threshold``, ``n_exceed``,
    ``rate_per_s``, ``sigma``, ``xi`` and ``{D: (mpm, lo, hi)}`` under ``levels``; NaN with fewer than
    :data:`MIN_EXCEEDANCES` excesses."""
    p = np.asarray(peaks, dtype=float)
    c = np.zeros(p.shape, bool) if censored is None else np.asarray(censored, dtype=bool)
    keep = np.isfinite(p)
    p, c = p[keep], c[keep]
    nan3 = (math.nan, math.nan, math.nan)
    if p.size == 0:
        return {"threshold": math.nan, "n_exceed": 0, "rate_per_s": math.nan, "sigma": math.nan, "xi": math.nan,
                "levels": {D: nan3 for D in durations}}
    u = float(np.quantile(p[~c] if np.any(~c) else p, quantile))
    above = p > u
    e, ce = p[above] - u, c[above]
    out = {"threshold": u, "n_exceed": int(e.size), "rate_per_s": e.size / total_time if total_time > 0 else math.nan,
           "sigma": math.nan, "xi": math.nan, "levels": {D: nan3 for D in durations}}
    if e.size < MIN_EXCEEDANCES or np.count_nonzero(~ce) < 2:
        return out
    sigma, xi, nll0 = gpd_fit(e, ce)
    out.update(sigma=sigma, xi=xi)
    z, zc = e[~ce], e[ce]
    for D in durations:
        n_d = out["rate_per_s"] * D
        if n_d <= 1.0:
            continue                      # fewer than one exceedance in D: the threshold is the answer's scale
        x_hat = return_level(u, sigma, xi, n_d) - u
        lo, hi = profile_interval(x_hat, lambda x: _profile(x, n_d, z, zc), nll0, level, lower_limit=0.0)
        out["levels"][D] = (u + x_hat, u + lo, u + hi)
    return out
