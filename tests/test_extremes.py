"""Gumbel maxima and MPM intervals (orchestrator/analysis/extremes.py): the fit against scipy, the
coverage of the 95 % interval measured by simulation from a known Gumbel, the pivot's Monte Carlo
scatter."""
import math

import numpy as np
import pytest
from scipy import stats

from orchestrator.analysis.extremes import MIN_MAXIMA, gumbel_ml, mpm_interval, pivot_quantiles


def test_the_vectorised_fit_is_scipys_maximum_likelihood():
    rng = np.random.default_rng(3)
    x = stats.gumbel_r.rvs(10.0, 2.0, size=(20, 12), random_state=rng)
    mu, beta = gumbel_ml(x)
    for i in range(20):
        loc, scale = stats.gumbel_r.fit(x[i])
        assert mu[i] == pytest.approx(loc, rel=1e-9) and beta[i] == pytest.approx(scale, rel=1e-9)
    # shift and scale equivariance: the fit of 1e6 + 1e3 x is 1e6 + 1e3 (mu, beta) (tensions in N)
    mu2, beta2 = gumbel_ml(1e6 + 1e3 * x)
    assert np.allclose(mu2, 1e6 + 1e3 * mu, rtol=1e-12) and np.allclose(beta2, 1e3 * beta, rtol=1e-9)


@pytest.mark.parametrize("n", [12, 40])
def test_the_95_percent_mpm_interval_covers_95_percent(n):
    """4000 samples of n maxima from Gumbel(10, 2); the MPM over 108 windows (3 h from 100 s) is
    10 + 2 ln 108. The share of intervals that contain it is 95 % within 2 points (the simulation's
    own standard error is 0.34 points; the percentile bootstrap this replaced gave 88-90 % at n = 12)."""
    rng = np.random.default_rng(100 + n)
    ratio = 108.0
    true = 10.0 + 2.0 * math.log(ratio)
    x = rng.gumbel(10.0, 2.0, size=(4000, n))
    mu, beta = gumbel_ml(x)
    lo, hi = pivot_quantiles(n, math.log(ratio))
    covered = np.mean((mu + beta * lo <= true) & (true <= mu + beta * hi))
    assert covered == pytest.approx(0.95, abs=0.02)
    # and one interval through the public function is the same arithmetic
    r = mpm_interval(x[0], ratio)
    assert r["ci_lo"] == pytest.approx(mu[0] + beta[0] * lo) and r["mpm"] == pytest.approx(mu[0] +
                                                                                          beta[0] * math.log(ratio))
    assert r["extrapolated"]


def test_the_pivot_quantiles_scatter_below_one_percent_of_the_width():
    c = math.log(108.0)
    ends = np.array([pivot_quantiles(12, c, 0.95, seed=s) for s in range(6)])
    width = np.mean(ends[:, 1] - ends[:, 0])
    assert np.all(ends.std(axis=0, ddof=1) < 0.01 * width)


def test_too_few_maxima_give_no_estimate():
    r = mpm_interval(np.arange(MIN_MAXIMA - 1, dtype=float), 10.0)
    assert math.isnan(r["mpm"]) and r["n"] == MIN_MAXIMA - 1
    assert not mpm_interval(np.random.default_rng(0).gumbel(size=MIN_MAXIMA), 10.0)["extrapolated"]
