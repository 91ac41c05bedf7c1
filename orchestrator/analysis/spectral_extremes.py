"""The most probable maximum of a Gaussian response from its mean, standard deviation and mean
zero-up-crossing period: the Rayleigh/Rice estimate.

For a stationary Gaussian process of mean m and standard deviation s, up-crossings of high levels
are nearly a Poisson stream (Rice 1944; Cramer and Leadbetter 1967). The level crossed up once on
average in a duration D is ``m + s sqrt(2 ln(D / Tz))``, with Tz the mean zero-up-crossing period
(``2 pi sqrt(m0 / m2)`` in spectral moments); for a narrow-banded process it is the mode of the
maximum's law, the MPM of offshore practice (its peaks are Rayleigh).

It rests on the response being Gaussian: drag (quadratic in the velocity) and the tendon's
tension (one-sided about its static value) make the tails heavier or lighter, which the block
maxima and peaks-over-threshold estimates, fitted to the tails themselves, see and this one does
not. Its interval is the sampling scatter of the per-run estimates across realisations (Student
t); it does not hold the model's error for a non-Gaussian response.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats

__all__ = ["rice_mpm", "rice_mpm_ensemble"]


def rice_mpm(mean: float, std: float, tz_s: float, duration: float) -> float:
    """``mean + std sqrt(2 ln(duration / tz_s))`` [units of the response]; the mean if D <= Tz."""
    n = duration / tz_s if tz_s > 0 else math.nan
    if not math.isfinite(n):
        return math.nan
    return mean + std * math.sqrt(2.0 * math.log(n)) if n > 1.0 else mean


def rice_mpm_ensemble(means, stds, tzs, duration: float, level: float = 0.95) -> tuple[float, float, float, int]:
    """The Rice MPM over ``duration`` [s] from the pooled moments of several records (mean of the means,
    root-mean-square of the standard deviations, mean Tz), and a Student-t interval from the scatter of
    the records' own estimates. Returns (mpm, lo, hi, n records used)."""
    m, s, tz = (np.asarray(v, dtype=float) for v in (means, stds, tzs))
    ok = np.isfinite(m) & np.isfinite(s) & np.isfinite(tz) & (tz > 0)
    m, s, tz = m[ok], s[ok], tz[ok]
    n = int(m.size)
    if n == 0:
        return math.nan, math.nan, math.nan, 0
    mpm = rice_mpm(float(m.mean()), float(np.sqrt(np.mean(s ** 2))), float(tz.mean()), duration)
    if n < 2:
        return mpm, math.nan, math.nan, n
    each = np.array([rice_mpm(a, b, c, duration) for a, b, c in zip(m, s, tz)])
    half = float(stats.t.ppf(0.5 + level / 2, n - 1) * each.std(ddof=1) / math.sqrt(n))
    return mpm, mpm - half, mpm + half, n
