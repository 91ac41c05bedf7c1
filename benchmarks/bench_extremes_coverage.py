"""Bias and coverage of the four extreme-value methods (orchestrator/analysis/extreme_estimates.py) on
three synthetic processes whose 3-hour most probable maximum is known by brute force, and of the
censored fits when about a third of the runs fail.

Run:  python benchmarks/bench_extremes_coverage.py [--ensembles 100] [--truth 400]

Processes (sampled at 0.5 s, drawn exactly by random Fourier coefficients):

* ``gaussian``: the slow mode at 44 s with 10 % damping and a wave band at 0.08 Hz (the process of
  tests/test_extreme_estimates.py);
* ``narrow-band``: one slow resonance at 112 s with 5 % damping and nothing else, like Case 2's
  surge: few cycles per record;
* ``drag-like``: the Gaussian process x passed through x + 0.15 x |x| (unit variance before), a tail
  heavier than Gaussian, like a drag-driven surge;
* ``drag-like, 10 % / 30 % failing``: the same, with each run failing (stopping) when it first passes
  the level that about 10 % (30 %) of 600 s runs reach: its blocks, cycles and maximum up to the
  failure enter as censored.

Each ensemble is 20 runs of 600 s with 120 s blocks (280 s for the narrow-band process). Prints, per
process and method, the mean estimate's bias in % of the true MPM's height above the mean, the share
of ensembles whose 95 % interval covers the truth, and how many ensembles gave no estimate.
"""
import argparse
import math
import time

import numpy as np

from orchestrator.analysis.extreme_estimates import METHODS, extreme_estimates
from orchestrator.analysis.extreme_samples import extreme_sample
from orchestrator.analysis.extremes import gumbel_ml

DT, D, RUN = 0.5, 10800.0, 600.0


def _resonance(f, fn, zeta):
    return 1 / ((1 - (f / fn) ** 2) ** 2 + (2 * zeta * f / fn) ** 2)


def gaussian_spectrum(f):
    S = 0.3 * _resonance(f, 1 / 44, 0.1) + 4.0 * np.exp(-((f - 0.08) / 0.02) ** 2)
    S[0] = 0.0
    return S


def narrow_spectrum(f):
    S = _resonance(f, 1 / 112, 0.05)
    S[0] = 0.0
    return S


def records(n, T, rng, spectrum):
    """``n`` records of unit variance of the process of one-sided PSD shape ``spectrum``."""
    N = int(round(T / DT))
    f = np.fft.rfftfreq(N, DT)
    S = spectrum(f)
    S = S / (S.sum() * f[1])
    a = np.sqrt(S * f[1]) * N / 2
    X = (rng.normal(size=(n, f.size)) + 1j * rng.normal(size=(n, f.size))) * a
    return np.fft.irfft(X, n=N, axis=1)


def drag(x):
    return x + 0.15 * x * np.abs(x)


PROCESSES = {
    "gaussian": (gaussian_spectrum, lambda x: x, 120.0),
    "narrow-band": (narrow_spectrum, lambda x: x, 280.0),
    "drag-like": (gaussian_spectrum, drag, 120.0),
}


def truth(name, n, rng):
    spectrum, g, _ = PROCESSES[name]
    maxima = np.concatenate([g(records(50, D, rng, spectrum)).max(axis=1) for _ in range(n // 50)])
    loc, _scale = gumbel_ml(maxima)
    return float(loc)


def ensemble(name, rng, fail_level=None):
    spectrum, g, block = PROCESSES[name]
    samples, n_failed = [], 0
    for r in g(records(20, RUN, rng, spectrum)):
        failed = False
        if fail_level is not None:
            over = np.flatnonzero(r > fail_level)
            if over.size:
                r, failed = r[: over[0] + 1], True
                n_failed += 1
        samples.append(extreme_sample(r, DT, block, failed=failed))
    return extreme_estimates(samples, [D]), n_failed


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ensembles", type=int, default=100)
    ap.add_argument("--truth", type=int, default=400, help="3-hour records for the true MPM")
    ap.add_argument("--only-failing", action="store_true", help="only the processes with failing runs")
    a = ap.parse_args()
    rng = np.random.default_rng(2026)
    t0 = time.perf_counter()
    cases = [("gaussian", None), ("narrow-band", None), ("drag-like", None), ("drag-like", 0.1), ("drag-like", 0.3)]
    if a.only_failing:
        cases = [c for c in cases if c[1]]
    truths = {}
    print(f"{'process':26s} {'method':7s} {'bias [% height]':>16s} {'coverage':>9s} {'no estimate':>12s}")
    for name, failing in cases:
        if name not in truths:
            truths[name] = truth(name, a.truth, rng)
        true = truths[name]
        level = None
        if failing:
            spectrum, g, _ = PROCESSES[name]
            level = float(np.quantile(g(records(2000, RUN, rng, spectrum)).max(axis=1), 1.0 - failing))
        est = {m: [] for m in METHODS}
        cover = {m: [] for m in METHODS}
        fails = []
        for _ in range(a.ensembles):
            e, nf = ensemble(name, rng, level)
            fails.append(nf)
            for m in METHODS:
                k = f"{m}_mpm_{D:g}s"
                est[m].append(e[k])
                cover[m].append(e[f"{k}_ci_lo"] <= true <= e[f"{k}_ci_hi"])
        label = name + (f", {np.mean(fails) / 20:.0%} failing" if failing else "")
        for m in METHODS:
            x = np.asarray(est[m])
            ok = np.isfinite(x)
            bias = 100 * (x[ok].mean() - true) / true if ok.any() else math.nan   # the processes' mean is 0
            cov = np.mean(np.asarray(cover[m])[ok]) if ok.any() else math.nan
            print(f"{label:26s} {m:7s} {bias:16.1f} {cov:9.1%} {np.count_nonzero(~ok):>5d} of {x.size}")
        print(f"{'':26s} true 3-hour MPM {true:.3f} (unit variance)")
    print(f"\n{time.perf_counter() - t0:.0f} s wall")


if __name__ == "__main__":
    main()
