"""Block maxima: a generalised extreme-value (GEV) fit of the maxima of blocks cut from each record,
and the most probable maximum over a duration D with a profile-likelihood interval.

Cutting a record into blocks gives several maxima per record, but a block of a few response
cycles is far from the Gumbel limit: the maxima of a Gaussian response over 2-3 slow periods have
a lighter tail than Gumbel (shape xi < 0), and a Gumbel fit of them extrapolated 90 times
overestimated the 3-hour MPM by 10 % of its distance from the mean and covered 37 % (the Gaussian
test of tests/test_extreme_estimates.py). The GEV law, ``F(x) = exp(-(1 + xi (x - mu) / sigma)^(-1/xi))``,
fits that shape (Gumbel at xi = 0).

The maximum over ``r = D / block`` blocks is GEV with ``mu_r = mu + sigma (r^xi - 1) / xi`` and
``sigma_r = sigma r^xi``; its mode, the MPM, is ``mu_r + sigma_r ((1 + xi)^-xi - 1) / xi``. The
interval is the profile likelihood's (``orchestrator.analysis.profile_likelihood``), xi held in
[-0.5, 0.5] as for the Pareto fit. Censored maxima (a record that failed) enter by their survival
probability.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from orchestrator.analysis.extremes import MIN_MAXIMA, gumbel_ml
from orchestrator.analysis.profile_likelihood import BIG, profile_interval

__all__ = ["gev_fit", "gev_mpm", "mpm_factor"]

XI_BOUNDS = (-0.5, 0.5)
_XI0 = 1e-6


def mpm_factor(xi: float, r: float) -> float:
    """h such that the MPM over r blocks is mu + sigma h."""
    if abs(xi) < _XI0:
        return math.log(r)
    rx = r ** xi
    return (rx - 1.0) / xi + rx * ((1.0 + xi) ** (-xi) - 1.0) / xi


def _nll(mu, sigma, xi, x, xc) -> float:
    if not (sigma > 0):
        return BIG
    if abs(xi) < _XI0:
        z, zc = (x - mu) / sigma, (xc - mu) / sigma
        return float(x.size * math.log(sigma) + np.sum(z + np.exp(-z)) - np.sum(np.log(-np.expm1(-np.exp(-zc)))))
    t, tc = 1.0 + xi * (x - mu) / sigma, 1.0 + xi * (xc - mu) / sigma
    if np.any(t <= 0) or np.any(tc <= 0):
        return BIG
    cens = -np.log(-np.expm1(-tc ** (-1.0 / xi)))
    return float(x.size * math.log(sigma) + (1.0 + 1.0 / xi) * np.log(t).sum() + np.sum(t ** (-1.0 / xi))
                 + np.sum(cens))


def _clip(xi):
    return min(max(xi, XI_BOUNDS[0]), XI_BOUNDS[1])


def gev_fit(maxima, censored=None) -> dict:
    """Maximum-likelihood GEV (``loc``, ``scale``, ``xi``, ``nll``) of the finite ``maxima``, on the
    standardised data (``center``, ``spread``) so that the optimiser sees numbers of order one; NaN with
    fewer than :data:`~orchestrator.analysis.extremes.MIN_MAXIMA`."""
    x = np.asarray(maxima, dtype=float)
    c = np.zeros(x.shape, bool) if censored is None else np.asarray(censored, dtype=bool)
    keep = np.isfinite(x)
    x, c = x[keep], c[keep]
    out = {"n": int(x.size), "n_censored": int(np.count_nonzero(c)), "loc": math.nan, "scale": math.nan,
           "xi": math.nan}
    if x.size < MIN_MAXIMA or np.ptp(x) == 0 or np.count_nonzero(~c) < 2:
        return out
    center, spread = float(x.mean()), float(x.std())
    z, zc = (x[~c] - center) / spread, (x[c] - center) / spread
    mu0, b0 = gumbel_ml(z)

    def f(p):
        xi = _clip(p[2])
        return _nll(p[0], math.exp(p[1]), xi, z, zc) + 1e6 * abs(p[2] - xi)

    best = None
    for xi0 in (-0.2, 0.0, 0.2):
        r = optimize.minimize(f, (float(mu0), math.log(float(b0)), xi0), method="Nelder-Mead",
                              options={"xatol": 1e-9, "fatol": 1e-11, "maxiter": 6000})
        if best is None or r.fun < best.fun:
            best = r
    out.update(loc=center + spread * best.x[0], scale=spread * math.exp(best.x[1]), xi=_clip(best.x[2]),
               nll=float(best.fun), _std=(center, spread, z, zc, best.x))
    return out


def gev_mpm(maxima, ratio: float, level: float = 0.95, censored=None, fit: dict | None = None) -> dict:
    """The MPM over ``ratio`` blocks and its profile-likelihood interval: ``mpm``, ``ci_lo``, ``ci_hi``
    with the fit's ``n``, ``n_censored``, ``loc``, ``scale``, ``xi`` (pass ``fit`` to reuse one)."""
    fit = fit or gev_fit(maxima, censored)
    out = {k: v for k, v in fit.items() if not k.startswith("_") and k != "nll"}
    out.update(ratio=float(ratio), mpm=math.nan, ci_lo=math.nan, ci_hi=math.nan)
    if math.isnan(fit["loc"]) or ratio < 1.0:
        return out
    center, spread, z, zc, p = fit["_std"]
    mu, lsig, xi = p[0], p[1], _clip(p[2])
    x_hat = mu + math.exp(lsig) * mpm_factor(xi, ratio)      # standardised MPM
    ref = mu - 3.0 * math.exp(lsig)                          # an excess reference below the MPM

    def profile(e):
        xd = ref + e

        def f(q):
            x2 = _clip(q[1])
            s = math.exp(q[0])
            return _nll(xd - s * mpm_factor(x2, ratio), s, x2, z, zc) + 1e6 * abs(q[1] - x2)

        best = min((optimize.minimize(f, (lsig, x0), method="Nelder-Mead", options={"xatol": 1e-8, "fatol": 1e-10})
                    for x0 in (xi, 0.0)), key=lambda r: r.fun)
        return float(best.fun)

    lo, hi = profile_interval(x_hat - ref, profile, fit["nll"], level, lower_limit=0.0)
    out.update(mpm=center + spread * x_hat, ci_lo=center + spread * (ref + lo), ci_hi=center + spread * (ref + hi))
    return out
