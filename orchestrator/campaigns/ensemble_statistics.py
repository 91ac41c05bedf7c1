"""Statistics across an ensemble's realisations, per sea state (``ensemble_statistics.csv``): the
responses' standard deviations with their intervals, the fatigue, and the extremes by four methods
side by side, with the console's closing table.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats as sstats

from orchestrator.analysis.extreme_estimates import METHODS, extreme_estimates, join_flags, lead_estimate
from orchestrator.campaigns.ensemble_rows import EXTREMES, RESPONSES, VALIDATED_METHODS

__all__ = ["ensemble_statistics", "extremes_table"]

def _ci_mean(x, level=0.95) -> tuple[float, float, float]:
    x = np.asarray([v for v in x if math.isfinite(v)], dtype=float)
    if x.size == 0:
        return math.nan, math.nan, math.nan
    m = float(x.mean())
    if x.size < 2:
        return m, math.nan, math.nan
    half = float(sstats.t.ppf(0.5 + level / 2, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size))
    return m, m - half, m + half


def _unit_suffix(key: str, unit: str) -> str:
    """The unit of an ``extreme_estimates`` key: levels carry the response's unit, counts, ratios, shapes
    and flags none."""
    if key.endswith(("_extrapolation", "_flag", "_n", "_n_censored", "_xi", "_n_exceed", "_reason", "_method")):
        return key
    if key.endswith("_rate_per_s") or key.endswith("_s"):
        return key
    return f"{key}_{unit}"


def ensemble_statistics(rows: list[dict], duration: float, mpm_durations=(10800.0,), level: float = 0.95) -> list[dict]:
    """Across the realisations of each sea state (Hs, Tp): the mean of each response's standard deviation
    with its confidence interval (Student t, shrinking as 1/sqrt(n), completed runs only); and for each
    of ``EXTREMES`` (largest surge, largest and least top tension) the most probable maximum (minimum)
    over the runs' analysed ``duration`` [s] and over each of ``mpm_durations`` [s] by four methods side
    by side, each with its interval (``orchestrator.analysis.extreme_estimates``): Gumbel of the runs'
    maxima, GEV of block maxima, Pareto of peaks over a threshold and Rayleigh/Rice. Failed
    realisations enter the extremes as censored (their last block and cycle are lower bounds) and are
    counted in ``n_failed``. A most probable least tension below zero is flagged ``slack``."""
    groups: dict = {}
    for r in rows:
        groups.setdefault((r["case"], r["tendon"], r["Hs_m"], r["Tp_s"]), []).append(r)
    out = []
    durations = (duration, *[D for D in mpm_durations if D != duration])
    for (case, tendon, hs, tp), rs in sorted(groups.items()):
        ok = [r for r in rs if r["status"] == "completed"]
        g = {"case": case, "tendon": tendon, "Hs_m": hs, "Tp_s": tp, "n_runs": len(rs), "n_completed": len(ok),
             "n_failed": sum(r["status"] == "failed" for r in rs), "duration_s": duration}
        for _, n in RESPONSES:
            m, lo, hi = _ci_mean([r[f"{n}_std"] for r in ok], level)
            g.update({f"{n}_std_mean": m, f"{n}_std_ci_lo": lo, f"{n}_std_ci_hi": hi})
        # fatigue from the completed runs only: a failed run's record ends at its failure, and its damage
        # rate over that stretch is not the sea state's
        dmg = [r.get("tension_fatigue_damage_per_year", math.nan) for r in ok]
        m, lo, hi = _ci_mean(dmg, level)
        g.update({"tension_fatigue_damage_per_year_mean": m, "tension_fatigue_damage_per_year_ci_lo": lo,
                  "tension_fatigue_damage_per_year_ci_hi": hi,
                  "tension_fatigue_life_years": 1.0 / m if math.isfinite(m) and m > 0 else math.nan,
                  "tension_fatigue_life_years_ci_lo": 1.0 / hi if math.isfinite(hi) and hi > 0 else math.nan,
                  "tension_fatigue_life_years_ci_hi": 1.0 / lo if math.isfinite(lo) and lo > 0 else math.nan,
                  "tension_fatigue_n_runs": sum(math.isfinite(v) for v in dmg),
                  "n_failed_before_cut": sum(bool(r.get("failed_before_cut")) for r in rs)})
        used = [r for r in rs if r["status"] in ("completed", "failed") and r.get("extremes")]
        for name, _col, sign, unit in EXTREMES:
            samples = [r["extremes"][name] for r in used if name in r["extremes"]]
            est = extreme_estimates(samples, durations, level, completed=[r["status"] == "completed" for r in used
                                                                          if name in r["extremes"]])
            for m in METHODS:
                if m not in VALIDATED_METHODS[name]:
                    for D in durations:
                        k = f"{m}_mpm_{D:g}s_flag"
                        est[k] = join_flags(est.get(k, ""), "not validated")
            for D in durations:
                lead = lead_estimate(est, D, sign, VALIDATED_METHODS[name])
                k = f"lead_mpm_{D:g}s"
                est.update({k: lead["mpm"], f"{k}_ci_lo": lead["ci_lo"], f"{k}_ci_hi": lead["ci_hi"],
                            f"{k}_method": lead["method"], f"{k}_flag": lead["flag"]})
            if name == "tension_min":
                for k in [k for k in est if k.endswith("_flag")]:
                    v = est.get(k[: -len("_flag")], math.nan)     # none where no record gave a sample
                    if math.isfinite(v) and v < 0:
                        est[k] = join_flags(est[k], "slack")
            g.update({f"{name}_{_unit_suffix(k, unit)}": v for k, v in est.items()
                      if k not in ("window_s", "block_s")})
            g.setdefault("_estimates", {})[name] = est
            g.setdefault("block_s", est.get("block_s", math.nan))
        out.append(g)
    return out


def extremes_table(ens: list[dict], mpm_durations) -> list[str]:
    """The console's closing table: per sea state and extreme, over each of ``mpm_durations``, the estimate
    the summary leads with and every method's MPM with its interval, or why it gave none."""
    lines = []
    for g in ens:
        lines.append(f"ensemble: {g['case']} {g['tendon']} Hs {g['Hs_m']:g} m Tp {g['Tp_s']:g} s: "
                     f"{g['n_completed']} completed, {g['n_failed']} failed ({g.get('n_failed_before_cut', 0)} before "
                     f"the cut, censored)")
        for name, _col, sign, unit in EXTREMES:
            est = g.get("_estimates", {}).get(name)
            if not est:
                continue
            scale, u = (1e6, "MN") if unit == "N" else (1.0, unit)
            for D in mpm_durations:
                k = f"lead_mpm_{D:g}s"
                head = (f"  {name} over {D:g} s: {est[k] / scale:.4g} {u} [{est[f'{k}_ci_lo'] / scale:.4g}, "
                        f"{est[f'{k}_ci_hi'] / scale:.4g}] by {est[f'{k}_method']}" if est[f"{k}_method"] else
                        f"  {name} over {D:g} s: no validated method ({', '.join(VALIDATED_METHODS[name])}) gave an "
                        "estimate")
                lines.append(head)
                for m in METHODS:
                    km = f"{m}_mpm_{D:g}s"
                    v = est.get(km, math.nan)
                    if math.isfinite(v):
                        flag = est.get(f"{km}_flag", "")
                        flag = flag.replace("not validated", "not validated for this extreme").strip()
                        lines.append(f"    {m:7s} {v / scale:.4g} [{est[f'{km}_ci_lo'] / scale:.4g}, "
                                     f"{est[f'{km}_ci_hi'] / scale:.4g}] {u}" + (f" ({flag})" if flag else ""))
                    else:
                        lines.append(f"    {m:7s} none: {est.get(f'{m}_reason') or 'no value over this duration'}")
    return lines
