"""The profile-likelihood interval of a return level (Coles 2001, section 2.6.6): the levels whose
best negative log-likelihood, the other parameters free, lies within chi2_1(level) / 2 of the
minimum. Shared by the block-maxima (GEV) and peaks-over-threshold (Pareto) fits."""
from __future__ import annotations

import math

from scipy import optimize, stats

__all__ = ["profile_interval", "BIG"]

BIG = 1e100
"""The negative log-likelihood of parameters outside the law's support: finite, so that the
optimisers' arithmetic stays finite."""


def profile_interval(x_hat: float, profile, nll_min: float, level: float = 0.95,
                     lower_limit: float = -math.inf) -> tuple[float, float]:
    """The ends of the interval around the estimate ``x_hat`` > 0 (an excess over a reference: the
    threshold or the location) where ``profile(x) - nll_min`` crosses chi2_1(level) / 2. An end not
    found within 1000 times ``x_hat``, or below ``lower_limit``, is NaN."""
    crit = 0.5 * stats.chi2.ppf(level, 1)

    def g(x):
        return profile(x) - nll_min - crit

    ends = []
    scale = abs(x_hat) or 1.0
    for direction in (-1.0, 1.0):
        a, step = x_hat, 0.1 * scale
        b = x_hat + direction * step
        while g(b) < 0:
            a, step = b, step * 2
            b = x_hat + direction * step
            if step > 1e3 * scale or b < lower_limit:
                b = None
                break
        ends.append(math.nan if b is None else optimize.brentq(g, min(a, b), max(a, b), xtol=1e-9 * scale))
    return ends[0], ends[1]
