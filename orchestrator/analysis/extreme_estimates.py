"""Four estimates of the most probable maximum (or minimum) over a duration D from an ensemble of
records, side by side, each with its interval:

* ``runs``: Gumbel of the records' maxima, extrapolated by max-stability, ``loc + scale ln(D / d)``
  with d the records' window (``orchestrator.analysis.extremes``);
* ``blocks``: GEV of the maxima of blocks of each record (``orchestrator.analysis.block_maxima``):
  several maxima per record, so more data per fit, at the price of a longer extrapolation;
* ``pot``: peaks over a threshold, pooled across records, generalised Pareto
  (``orchestrator.analysis.peaks_over_threshold``): the whole ensemble's time enters, so D is within
  the data when the ensemble is longer than D;
* ``rice``: the Rayleigh/Rice level from the moments (``orchestrator.analysis.spectral_extremes``):
  exact for a Gaussian narrow-banded response, blind to the tails' shape.

They agree when the response is stationary, the records long enough and the tails Gaussian-like;
where they disagree, the tail-fitted ones (blocks, pot) say what the data say.

A minimum is the maximum of the negated series: the samples carry the sign, and the results are
given back in the response's own sign (a most probable minimum, with its interval's ends swapped).
"""
from __future__ import annotations

import math

import numpy as np

from orchestrator.analysis.block_maxima import gev_fit, gev_mpm
from orchestrator.analysis.extremes import MAX_EXTRAPOLATION, MIN_MAXIMA, gumbel_fit, mpm_interval
from orchestrator.analysis.peaks_over_threshold import MIN_EXCEEDANCES, POT_QUANTILE, pot_mpm
from orchestrator.analysis.spectral_extremes import rice_mpm_ensemble

__all__ = ["METHODS", "extreme_estimates", "exceedance_laws", "lead_estimate", "join_flags", "FLAG_SEPARATOR"]

METHODS = ("runs", "blocks", "pot", "rice")


FLAG_SEPARATOR = "; "
"""Between the flags of one estimate (``extrapolated; 3 censored``)."""


def join_flags(*flags: str) -> str:
    """The non-empty ``flags`` as one flag text."""
    return FLAG_SEPARATOR.join(f for f in flags if f)


def _flag(ratio: float, n: int, n_min: int, n_censored: int = 0) -> str:
    parts = []
    if ratio > MAX_EXTRAPOLATION:
        parts.append("extrapolated")
    if n < n_min:
        parts.append("too few maxima" if n_min == MIN_MAXIMA else "too few exceedances")
    if n_censored:
        parts.append(f"{n_censored} censored")
    return FLAG_SEPARATOR.join(parts)


CENSORED_SHARE_FLAG = 0.1
"""A share of failed runs above this is flagged ``heavily censored``. On a drag-like response
(benchmarks/bench_extremes_coverage.py, 100 ensembles of 20 runs of 600 s) the censored fits
over-correct, on the safe side: the 3-hour MPM's bias in % of its height was +1.6 (runs), +3.1
(blocks), +3.7 (pot) with 10 % of the runs failing, and +5.7, +9.4, +16.1 with 30 %, where the runs'
interval covered 73-82 % (docs/ensembles.md)."""


def _failure_flags(share: float, D: float, window: float) -> str:
    """The flags a share of failed runs puts on an estimate over ``D``: ``heavily censored`` above
    :data:`CENSORED_SHARE_FLAG`, and ``model limit within D`` when runs failing at that share per window
    make a failure within D more likely than not (the MPM then lies beyond what the model can run)."""
    if not share:
        return ""
    parts = []
    if share > CENSORED_SHARE_FLAG:
        parts.append("heavily censored")
    if math.isfinite(window) and window > 0 and 1.0 - (1.0 - share) ** (D / window) > 0.5:
        parts.append("model limit within D")
    return FLAG_SEPARATOR.join(parts)


def _why_not_fitted(fit: dict, what: str, hint: str) -> str:
    """Why a Gumbel or GEV fit gave no estimate ("" when it did)."""
    if math.isfinite(fit["loc"]):
        return ""
    n, nc = fit["n"], fit["n_censored"]
    if n < MIN_MAXIMA:
        return f"too few {what}: {n}, {MIN_MAXIMA} needed ({hint})"
    if n - nc < 2:
        return f"too few uncensored {what}: {n - nc} of {n} (the others failed), 2 needed"
    return f"the {n} {what} are all equal"


def _why_no_pot(pot: dict, n_peaks: int, n_records: int) -> str:
    """Why peaks over threshold gave no estimate ("" when it did), naming the narrow-band case in which
    declustering by cycles leaves too few peaks."""
    if math.isfinite(pot["xi"]):
        return ""
    per = n_peaks / n_records if n_records else 0.0
    text = (f"too few exceedances: {pot['n_exceed']} of {n_peaks} declustered peaks above the threshold, "
            f"{MIN_EXCEEDANCES} needed")
    if n_peaks * (1.0 - POT_QUANTILE) < MIN_EXCEEDANCES:
        text += (f"; {per:.1f} cycles per record: a slow narrow-band response, whose cycles are too few to "
                 f"decluster into enough peaks (fall back on blocks or runs, or longer records)")
    return text


def _pooled(samples: list[dict], key: str, last_flag: str):
    vals, cens = [], []
    for s in samples:
        v = s[key]
        vals.extend(v)
        c = [False] * len(v)
        if v and s[last_flag]:
            c[-1] = True
        cens.extend(c)
    return np.asarray(vals, float), np.asarray(cens, bool)


def extreme_estimates(samples: list[dict], durations, level: float = 0.95, completed=None) -> dict:
    """Each method's estimate over each of ``durations`` [s] from the records' ``samples``
    (``orchestrator.analysis.extreme_samples.extreme_sample``). ``completed`` flags the records that
    ran to their end (default: those whose maximum is not censored); Rice uses those only.

    Returns a flat dict: ``{method}_mpm_{D}s``, ``..._ci_lo``, ``..._ci_hi``, ``..._extrapolation``,
    ``..._flag`` for each method and D, and the fits' parameters (``runs_n``, ``blocks_n``,
    ``blocks_loc``, ``blocks_scale``, ``blocks_xi``, ``pot_threshold``, ``pot_n_exceed``, ``pot_sigma``, ``pot_xi``,
    ``rice_n``). Estimates are in the response's units and sign; the fits' parameters are those of the
    series the maxima were taken of (for a minimum, the negated series).
    """
    if not samples:
        return {}
    sign = samples[0]["sign"]
    completed = [not s["maximum_censored"] for s in samples] if completed is None else list(completed)
    full = [s["window_s"] for s, ok in zip(samples, completed) if ok and s["window_s"] > 0]
    some = [s["window_s"] for s in samples if s["window_s"] > 0]
    window = float(np.median(full or some)) if (full or some) else math.nan
    block = float(samples[0]["block_s"])
    out: dict = {"window_s": window, "block_s": block}

    failed_share = float(np.mean([bool(s["maximum_censored"]) for s in samples]))

    def put(method, D, mpm, lo, hi, ratio, flag):
        lo, hi = (lo, hi) if sign > 0 else (-hi, -lo)
        k = f"{method}_mpm_{D:g}s"
        flag = join_flags(flag, _failure_flags(failed_share, D, window))
        out.update({k: sign * mpm, f"{k}_ci_lo": lo, f"{k}_ci_hi": hi, f"{k}_extrapolation": ratio,
                    f"{k}_flag": flag})

    maxima = np.array([s["maximum"] for s in samples], float)
    mcens = np.array([s["maximum_censored"] for s in samples], bool)
    fit = gumbel_fit(maxima, mcens)
    out.update(runs_n=fit["n"], runs_n_censored=fit["n_censored"], runs_loc=fit["loc"], runs_scale=fit["scale"],
               runs_reason=_why_not_fitted(fit, "run maxima", "one per run; give more seeds"))
    for D in durations:
        e = mpm_interval(maxima, D / window, level, mcens)
        put("runs", D, e["mpm"], e["ci_lo"], e["ci_hi"], e["ratio"], _flag(e["ratio"], e["n"], MIN_MAXIMA, e["n_censored"]))

    bx, bc = _pooled(samples, "blocks", "blocks_censored_last")
    fit = gev_fit(bx, bc)
    out.update(blocks_n=fit["n"], blocks_n_censored=fit["n_censored"], blocks_loc=fit["loc"],
               blocks_scale=fit["scale"], blocks_xi=fit["xi"],
               blocks_reason=_why_not_fitted(fit, "block maxima", f"blocks of {block:g} s in windows of {window:g} s; "
                                             "give a shorter --block, longer runs or more seeds"))
    for D in durations:
        e = gev_mpm(bx, D / block, level, bc, fit=fit)
        put("blocks", D, e["mpm"], e["ci_lo"], e["ci_hi"], e["ratio"],
            _flag(e["ratio"], e["n"], MIN_MAXIMA, e["n_censored"]))

    px, pc = _pooled(samples, "peaks", "peaks_censored_last")
    total = float(sum(s["window_s"] for s in samples))
    pot = pot_mpm(px, durations, total, pc, level)
    out.update(pot_threshold=pot["threshold"], pot_n_exceed=pot["n_exceed"], pot_sigma=pot["sigma"],
               pot_xi=pot["xi"], pot_rate_per_s=pot["rate_per_s"], pot_reason=_why_no_pot(pot, px.size, len(samples)))
    for D in durations:
        mpm, lo, hi = pot["levels"][D]
        ratio = D / total if total > 0 else math.nan
        put("pot", D, mpm, lo, hi, ratio, _flag(ratio, pot["n_exceed"], MIN_EXCEEDANCES, int(np.count_nonzero(pc))))

    ok = [s for s, c in zip(samples, completed) if c]
    means, stds, tzs = (np.array([s[k] for s in ok], float) for k in ("mean", "std", "tz_s"))
    out.update(rice_mean=float(np.mean(means)) if ok else math.nan,
               rice_std=float(np.sqrt(np.mean(stds ** 2))) if ok else math.nan,
               rice_tz_s=float(np.mean(tzs)) if ok else math.nan)
    for D in durations:
        mpm, lo, hi, n = rice_mpm_ensemble(means, stds, tzs, D, level)
        ratio = D / window
        flag = join_flags("extrapolated" if ratio > MAX_EXTRAPOLATION else "", "" if n >= 2 else "too few records")
        put("rice", D, mpm, lo, hi, ratio, flag)
        out["rice_n"] = n
    out["rice_reason"] = ("" if out.get("rice_n", 0) >= 2 else
                          f"too few completed records with moments: {out.get('rice_n', 0)}, 2 needed for its interval")
    return out


def lead_estimate(est: dict, D: float, sign: float, methods) -> dict:
    """The estimate a summary leads with over ``D`` [s]: of ``methods`` (those the validation against long
    runs supports for this extreme), the most conservative finite one, the largest MPM of a maximum and
    the least of a minimum (``sign`` -1), with its interval and its method; NaN and an empty method when
    none of them gave a value."""
    best = None
    for m in methods:
        k = f"{m}_mpm_{D:g}s"
        v = est.get(k, math.nan)
        if math.isfinite(v) and (best is None or sign * v > sign * est[f"{best}_mpm_{D:g}s"]):
            best = m
    if best is None:
        return {"method": "", "mpm": math.nan, "ci_lo": math.nan, "ci_hi": math.nan, "flag": ""}
    k = f"{best}_mpm_{D:g}s"
    return {"method": best, "mpm": est[k], "ci_lo": est[f"{k}_ci_lo"], "ci_hi": est[f"{k}_ci_hi"],
            "flag": est.get(f"{k}_flag", "")}


def exceedance_laws(est: dict, block_s: float, x) -> dict:
    """The exceedance probability ``P(max over block_s > x)`` under each fitted law, for the figure
    that sets them against the empirical block maxima; ``x`` is a level of the series the maxima were
    taken of (for a minimum, the negated series)."""
    x = np.asarray(x, dtype=float)
    laws = {}
    if math.isfinite(est.get("runs_scale", math.nan)):
        # the runs' Gumbel law carried to one block by max-stability
        mu, b = est["runs_loc"] + est["runs_scale"] * math.log(block_s / est["window_s"]), est["runs_scale"]
        laws["runs (Gumbel)"] = -np.expm1(-np.exp(-(x - mu) / b))
    if math.isfinite(est.get("blocks_scale", math.nan)):
        mu, b, xi = est["blocks_loc"], est["blocks_scale"], est["blocks_xi"]
        t = np.exp(-(x - mu) / b) if abs(xi) < 1e-6 else np.clip(1 + xi * (x - mu) / b, 0, None) ** (-1 / xi)
        laws["blocks (GEV)"] = -np.expm1(-t)
    if math.isfinite(est.get("pot_xi", math.nan)):
        u, s, xi, lam = est["pot_threshold"], est["pot_sigma"], est["pot_xi"], est["pot_rate_per_s"]
        z = np.maximum(x - u, 0.0)
        surv = np.exp(-z / s) if abs(xi) < 1e-6 else np.clip(1 + xi * z / s, 0, None) ** (-1 / xi)
        laws["peaks over threshold (Pareto)"] = np.where(x >= u, -np.expm1(-lam * block_s * surv), np.nan)
    if math.isfinite(est.get("rice_std", math.nan)) and est["rice_tz_s"] > 0:
        m, s, tz = est["rice_mean"], est["rice_std"], est["rice_tz_s"]
        up = block_s / tz * np.exp(-0.5 * ((x - m) / s) ** 2)
        laws["Rayleigh/Rice"] = np.where(x >= m, -np.expm1(-up), np.nan)
    return laws
