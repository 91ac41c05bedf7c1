"""Gumbel fits of maxima and the most probable maximum (MPM) over a longer duration, with intervals
that hold their stated coverage.

The Gumbel law is a location-scale family, so for maximum-likelihood estimates (mu, beta) of a
sample of n maxima the quantity ``(q - mu_hat) / beta_hat`` has, for any quantile q = mu + c beta of
the law, a distribution that depends on n and c only, not on mu or beta. Its quantiles, simulated
once from the standard Gumbel, turn (mu_hat, beta_hat) into an interval for q with the stated
coverage up to the Monte Carlo error of those quantiles: a parametric bootstrap-t on an exact pivot,
which accounts for the fit (its bias and the scale's uncertainty at small n). The naive
percentile bootstrap of the fitted MPM covered 88-90 % at n = 12 (issue 17); this one covers
95 % within the simulation error (tests/test_extremes.py).

The MPM over a duration D, from maxima over windows of length d, is the mode of the Gumbel law of the
maximum over D: mu + beta ln(D / d) (the law is max-stable), that is c = ln(D / d).
"""
from __future__ import annotations

import functools
import hashlib
import math

import numpy as np

__all__ = ["gumbel_ml", "gumbel_ml_censored", "gumbel_fit", "mpm_interval", "pivot_quantiles", "MIN_MAXIMA",
           "MAX_EXTRAPOLATION", "N_PIVOT"]

MIN_MAXIMA = 10
"""Fewer maxima than this give no fit (NaN): below it the scale is too uncertain to extrapolate."""
MAX_EXTRAPOLATION = 20.0
"""Duration ratios D / d above this are flagged (``extrapolated``): Gumbel's tail, fitted on shorter
windows, then decides the answer more than the data do."""
N_PIVOT = 20000
"""Simulated samples for the pivot's quantiles: their Monte Carlo scatter is below 1 % of the
interval's width at n = 12 (tests/test_extremes.py)."""

def gumbel_ml(x) -> tuple[np.ndarray, np.ndarray]:
    """Maximum-likelihood (loc, scale) of the Gumbel law for each row of ``x`` (shape (..., n)).

    The scale solves beta = mean(x) - sum(x w) / sum(w) with w = exp(-x / beta), by Newton from the
    moment estimate; then loc = -beta ln(mean(w)). Vectorised over rows (thousands of samples at once).
    """
    x = np.asarray(x, dtype=float)
    xbar = x.mean(axis=-1, keepdims=True)
    xs = x - xbar                      # shift for range: the equations are shift-equivariant
    sd = xs.std(axis=-1, ddof=1, keepdims=True)
    beta = np.where(sd > 0, sd * math.sqrt(6) / math.pi, 1.0)
    for _ in range(60):
        w = np.exp(-(xs - xs.max(axis=-1, keepdims=True)) / beta)
        s0, s1, s2 = w.sum(-1, keepdims=True), (xs * w).sum(-1, keepdims=True), (xs * xs * w).sum(-1, keepdims=True)
        g = beta - (0.0 - s1 / s0)     # mean(xs) = 0
        dg = 1.0 + (s2 / s0 - (s1 / s0) ** 2) / beta ** 2
        step = g / dg
        beta = np.maximum(beta - step, beta * 0.1)
        if np.all(np.abs(step) <= 1e-12 * beta):
            break
    m = xs.max(axis=-1, keepdims=True)
    w = np.exp(-(xs - m) / beta)
    loc = m - beta * np.log(w.sum(-1, keepdims=True) / x.shape[-1]) + xbar
    return loc[..., 0], beta[..., 0]


@functools.lru_cache(maxsize=256)
def pivot_quantiles(n: int, c: float, level: float = 0.95, n_sim: int = N_PIVOT, seed: int = 0) -> tuple:
    """The (1 - level) / 2 and (1 + level) / 2 quantiles of ``(c - mu_hat) / beta_hat`` for ML fits of
    ``n`` standard Gumbel maxima: they depend on (n, c, level) only, so they are simulated once, from
    a stream seeded by those alone (no other sea state, no order of computation moves them)."""
    key = hashlib.sha256(repr((n, round(c, 12), level, seed)).encode()).digest()
    rng = np.random.default_rng(int.from_bytes(key[:8], "little"))
    mu, beta = gumbel_ml(rng.gumbel(0.0, 1.0, size=(n_sim, n)))
    a = (1 - level) / 2
    lo, hi = np.quantile((c - mu) / beta, (a, 1 - a))
    return float(lo), float(hi)


def gumbel_ml_censored(x, censored) -> tuple[float, float]:
    """Maximum-likelihood (loc, scale) of the Gumbel law from maxima ``x`` of which those flagged in
    ``censored`` are only lower bounds (a realisation that failed before its window ended: its maximum
    would have been at least the value reached). Those enter by their survival probability
    ``1 - F(x)`` instead of the density, so that they pull the fit up instead of being dropped."""
    from scipy.optimize import minimize
    x = np.asarray(x, dtype=float)
    c = np.asarray(censored, dtype=bool)
    xbar, sd = x.mean(), x.std() or 1.0
    z0 = (x - xbar) / sd               # standardised: the optimiser sees O(1) numbers, in m or in N
    mu0, b0 = gumbel_ml(z0[~c]) if np.count_nonzero(~c) >= 2 else (0.0, 1.0)

    def nll(p):
        mu, lb = p
        b = math.exp(lb)
        z = (z0 - mu) / b
        obs = np.sum(lb + z[~c] + np.exp(-z[~c]))
        # log(1 - exp(-exp(-z))) without cancellation for large z
        cens = -np.sum(np.log(-np.expm1(-np.exp(-z[c]))))
        return float(obs + cens)

    r = minimize(nll, (float(mu0), math.log(float(b0))), method="Nelder-Mead",
                 options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 4000})
    return float(xbar + sd * r.x[0]), float(sd * math.exp(r.x[1]))


def gumbel_fit(maxima, censored=None) -> dict:
    """Maximum-likelihood Gumbel fit of the finite ``maxima``: ``n`` (all of them), ``n_censored``,
    ``loc``, ``scale`` (NaN with fewer than :data:`MIN_MAXIMA` or all equal). ``censored`` flags the
    maxima that are only lower bounds (:func:`gumbel_ml_censored`)."""
    x = np.asarray(maxima, dtype=float)
    c = np.zeros(x.shape, bool) if censored is None else np.asarray(censored, dtype=bool)
    keep = np.isfinite(x)
    x, c = x[keep], c[keep]
    out = {"n": int(x.size), "n_censored": int(np.count_nonzero(c))}
    if x.size < MIN_MAXIMA or np.ptp(x) == 0 or np.count_nonzero(~c) < 2:
        return {**out, "loc": math.nan, "scale": math.nan}
    mu, beta = gumbel_ml_censored(x, c) if c.any() else gumbel_ml(x)
    return {**out, "loc": float(mu), "scale": float(beta)}


def mpm_interval(maxima, ratio: float, level: float = 0.95, censored=None) -> dict:
    """The MPM over ``ratio`` times the windows the ``maxima`` were taken over, and its interval.

    Returns ``n``, ``n_censored``, ``loc``, ``scale``, ``mpm``, ``ci_lo``, ``ci_hi``, ``ratio`` and
    ``extrapolated`` (ratio > :data:`MAX_EXTRAPOLATION`). Fewer than :data:`MIN_MAXIMA` finite maxima
    give NaNs. With censored maxima the pivot of the uncensored sample of the same size is used: the
    interval is then approximate (its coverage was measured for uncensored samples only).
    """
    fit = gumbel_fit(maxima, censored)
    out = {**fit, "ratio": float(ratio), "extrapolated": bool(ratio > MAX_EXTRAPOLATION)}
    if math.isnan(fit["loc"]):
        return {**out, "mpm": math.nan, "ci_lo": math.nan, "ci_hi": math.nan}
    mu, beta, c = fit["loc"], fit["scale"], math.log(ratio)
    z_lo, z_hi = pivot_quantiles(fit["n"], c, level)
    return {**out, "mpm": mu + beta * c, "ci_lo": mu + beta * z_lo, "ci_hi": mu + beta * z_hi}
