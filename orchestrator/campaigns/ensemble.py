"""Stochastic ensembles: many sea realisations and sea states, each an independent co-simulation on a
Dask worker, with response statistics across realisations and extreme-value fits.

Design:

* One task per realisation (a base scenario with a seed, an Hs and a peak
  period). Each task runs in a worker *process* (the FMUs hold the GIL, and
  pythonfmu caches modules per process), writes its result folder under a
  temporary name and renames it when finished, so a folder
  ``runs/<tag>/`` exists only complete. A rerun of the same command skips
  every realisation whose folder exists with the same resolved scenario (its hash names the folder):
  an interrupted ensemble loses nothing done, and a rerun with other settings reuses nothing.
  Failed realisations are retried unless asked not to.
* A realisation that fails inside the model (slack tendon, flooded hull)
  is a result, recorded with its reason; a worker that dies is replaced by
  Dask and its task rerun (``retries``). A fault of the setup (FMUs that do
  not load, a folder no worker can write) stops the whole ensemble.
* A realisation is defined by its scenario alone: the seed sets the random
  phases, so seed s gives the same time series alone, in an ensemble, on
  any worker.
* The embedded default is a ``LocalCluster`` of worker processes; give a
  scheduler address to run on a real cluster (docs/ensembles.md).
"""
from __future__ import annotations

import math
import os
import shutil
import socket
import time
import uuid
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import stats as sstats

from orchestrator.app.atomic import atomic_write, read_json_row, write_csv, write_json
from orchestrator.analysis.extreme_estimates import METHODS, extreme_estimates, join_flags, lead_estimate
from orchestrator.analysis.extreme_samples import block_length, censored_at_failure, extreme_sample
from orchestrator.analysis.extremes import gumbel_fit  # noqa: F401 - re-exported
from orchestrator.analysis.response_statistics import psd_segment, response_statistics, welch_psd
from orchestrator.engine.outputs import probe_column

__all__ = ["Realisation", "parse_list", "expand", "run_realisation", "run_ensemble", "ensemble_statistics",
           "gumbel_fit", "SUMMARY_COLUMNS", "SetupError", "MAX_REALISATIONS"]

# the responses summarised per realisation: column, short name
# (None: the tendon's probe column, named after the scenario's probe height, orchestrator/engine/outputs.py)
RESPONSES = [("hull_surge_m", "surge_m"), ("hull_pitch_rad", "pitch_rad"), ("top_tension_N", "tension_N"),
             (None, "tendon_probe_m")]
APPLIED_SEA_COLUMNS = ("spectrum", "applied_Hs_m", "applied_Tp_s", "applied_gamma", "applied_peak_frequency_Hz")
"""The sea as applied (orchestrator/app/results.py, ``applied_sea``): JONSWAP's Tp = 0 and gamma = 0 resolved,
a table's own Hs."""
SUMMARY_COLUMNS = (["tag", "case", "tendon", "Hs_m", "Tp_s", "seed", *APPLIED_SEA_COLUMNS, "status", "message",
                    "end_time_s",
                    "wall_time_s", "worker", "window_s", "transient_s", "block_s", "probe_height_m",
                    "tension_fatigue_damage_per_year", "tension_fatigue_life_years", "failed_before_cut"]
                   + [f"{n}_{s}" for _, n in RESPONSES for s in ("mean", "std", "min", "max", "maxabs_dev")])

# the extremes estimated across realisations: name, column, sign (-1: a minimum), unit
EXTREMES = [("surge_max", "hull_surge_m", 1.0, "m"), ("tension_max", "top_tension_N", 1.0, "N"),
            ("tension_min", "top_tension_N", -1.0, "N")]
# the methods the validation against 3-hour runs supports for each extreme (docs/ensembles.md,
# benchmarks/bench_extremes_validation.py); a summary leads with the most conservative of them
VALIDATED_METHODS = {"surge_max": ("blocks", "pot"), "tension_max": ("blocks", "pot"), "tension_min": ("runs",)}
# the responses whose ensemble-averaged PSD is reported
PSD_RESPONSES = [("hull_surge_m", "surge_m", "m"), ("hull_pitch_rad", "pitch_rad", "rad"),
                 ("top_tension_N", "tension_N", "N")]

MAX_REALISATIONS = 10000
"""Realisations of one ensemble, checked before any is expanded (10000 three-hour runs are about
four CPU-years of this machine)."""


class SetupError(RuntimeError):
    """A fault of the ensemble's setup (FMUs that do not load, a folder a worker cannot see): no
    realisation can run, so the ensemble stops instead of recording each as failed."""


@dataclass
class Realisation:
    tag: str
    scenario: object      # a resolved Scenario

    @property
    def folder(self) -> str:
        """``runs/<folder>``: the tag and the hash of every resolved setting (``Scenario.identity``), so
        that a rerun with another duration, step, forcing or node count never takes an old result
        for its own."""
        return f"{self.tag}-{self.scenario.identity()[:12]}"

    @property
    def key(self) -> dict:
        w = self.scenario["waves"]
        return {"Hs_m": float(w["Hs"]), "Tp_s": float(w["Tp"]), "seed": int(w["seed"])}


def parse_list(text: str, kind=float, name: str = "list") -> list:
    """``"1-4,7"`` -> [1, 2, 3, 4, 7] for integers; ``"6,9"`` -> [6.0, 9.0] for floats. ``name`` (the
    option) names the list in errors; at most :data:`MAX_REALISATIONS` items, counted before any
    range is expanded."""
    out, count = [], 0
    what = "an integer" if kind is int else "a number"
    for part in str(text).split(","):
        part = part.strip()
        if not part:
            continue
        if kind is int and "-" in part[1:]:
            a, b = part[0] + part[1:].split("-", 1)[0], part[1:].split("-", 1)[1]
            try:
                a, b = int(a), int(b)
            except ValueError:
                raise ValueError(f"{name} {text!r}: range {part!r} is not two integers a-b") from None
            if b < a:
                raise ValueError(f"{name} {text!r}: range {part!r}: the end is below the start")
            count += b - a + 1
            if count > MAX_REALISATIONS:
                break
            out.extend(range(a, b + 1))
        else:
            try:
                v = kind(part)
            except ValueError:
                raise ValueError(f"{name} {text!r}: {part!r} is not {what}") from None
            if isinstance(v, float) and not math.isfinite(v):
                raise ValueError(f"{name} {text!r}: {part!r} is not finite")
            count += 1
            out.append(v)
        if count > MAX_REALISATIONS:
            break
    if count > MAX_REALISATIONS:
        raise ValueError(f"{name} {text!r}: more than {MAX_REALISATIONS} values")
    if not out:
        raise ValueError(f"{name} {text!r}: empty list")
    return out


def expand(base, seeds, hs_list=None, tp_list=None) -> list[Realisation]:
    """Every combination of seed, Hs and Tp on the base scenario (None: the base's value)."""
    kind = base["waves"]["spectrum"]
    if hs_list and kind in ("table", "series"):
        raise ValueError(f"--hs {','.join(f'{h:g}' for h in hs_list)}: waves.spectrum = {kind} takes its Hs from its "
                         f"{'spectrum_table' if kind == 'table' else 'elevation_series'}, so every Hs would be the "
                         f"same runs")
    if tp_list and kind in ("pierson-moskowitz", "table", "series"):
        raise ValueError(f"--tp {','.join(f'{t:g}' for t in tp_list)}: waves.spectrum = {kind} does not take a peak "
                         f"period (use spectrum = jonswap)")
    from fmus.waves.sea_parameters import SPECTRUM_READS
    free = base["run"]["forcing"] == "none"
    if len(seeds) > 1 and (free or "seed" not in SPECTRUM_READS[kind]):
        why = ("run.forcing = none applies no sea" if free else
               f"waves.spectrum = {kind} has no random phases")
        raise ValueError(f"--seeds: {why}, so every seed would be the same run (give one seed)")
    if free and (hs_list and len(hs_list) > 1 or tp_list and len(tp_list) > 1):
        raise ValueError("--hs/--tp: run.forcing = none applies no sea, so every sea state would be the same run")
    hs_list = hs_list or [base["waves"]["Hs"]]
    tp_list = tp_list or [base["waves"]["Tp"]]
    n = len(hs_list) * len(tp_list) * len(seeds)
    if n > MAX_REALISATIONS:
        raise ValueError(f"the grid has {n} realisations ({len(seeds)} seeds x {len(hs_list)} Hs x {len(tp_list)} "
                         f"Tp): at most {MAX_REALISATIONS}")
    out = []
    for hs in hs_list:
        for tp in tp_list:
            for s in seeds:
                sc = base.with_overrides({"waves": {"Hs": float(hs), "Tp": float(tp), "seed": int(s)}})
                tag = f"{base.name}_{sc['tendon']['model']}_hs{hs:g}_tp{tp:g}_seed{s}"
                out.append(Realisation(tag, sc))
    tags = [r.tag for r in out]
    if len(set(tags)) != len(tags):
        raise ValueError("the grid repeats a realisation (a seed, Hs or Tp given twice)")
    return out


def _summarise(sc, tag: str, run_dir: Path, res, analysis: dict) -> dict:
    """One realisation's row: its statistics over the window from ``analysis["transient_s"]`` and, under
    ``extremes``, the data of each extreme-value estimate (``EXTREMES``) with blocks of
    ``analysis["block_s"]``; a failed run's last block and cycle are censored."""
    transient = float(analysis["transient_s"])
    w = sc["waves"]
    row = {"tag": tag, "case": sc.name, "tendon": sc["tendon"]["model"], "Hs_m": float(w["Hs"]),
           "Tp_s": float(w["Tp"]), "seed": int(w["seed"]), "status": res.status,
           "message": " ".join(res.message.split())[:500], "end_time_s": res.end_time,
           "wall_time_s": res.wall_time, "worker": f"{socket.gethostname()}:{os.getpid()}", "window_s": 0.0,
           "transient_s": transient, "block_s": float(analysis["block_s"]), "analysis": dict(analysis),
           "probe_height_m": float(sc["tendon"]["probe_height"]),
           "extremes": {}}
    from orchestrator.app.results import applied_sea_of
    sea = applied_sea_of(sc) or {}
    row.update({"spectrum": w["spectrum"], "applied_Hs_m": sea.get("Hs_m"), "applied_Tp_s": sea.get("Tp_s"),
                "applied_gamma": sea.get("gamma"), "applied_peak_frequency_Hz": sea.get("peak_frequency_Hz")})
    for _, n in RESPONSES:
        for s in ("mean", "std", "min", "max", "maxabs_dev"):
            row[f"{n}_{s}"] = math.nan
    row["tension_fatigue_damage_per_year"] = math.nan
    row["tension_fatigue_life_years"] = math.nan
    row["failed_before_cut"] = False
    path = run_dir / "timeseries.csv"
    if path.is_file():
        d = np.genfromtxt(path, delimiter=",", names=True)
        d = np.atleast_1d(d)
        if d.size >= 1:
            sel = d["time_s"] >= transient
            if d.size >= 8 and np.count_nonzero(sel) >= 8:
                dt = float(np.median(np.diff(d["time_s"])))
                row["window_s"] = float(d["time_s"][sel][-1] - d["time_s"][sel][0])
                for col, n in RESPONSES:
                    col = col or probe_column(sc["tendon"]["probe_height"])
                    st = response_statistics(d[col][sel], dt, segment_s=min(100.0, row["window_s"]))
                    row.update({f"{n}_mean": st.mean, f"{n}_std": st.std, f"{n}_min": st.minimum,
                                f"{n}_max": st.maximum, f"{n}_maxabs_dev": st.max_abs_deviation})
                for name, col, sign, _unit in EXTREMES:
                    row["extremes"][name] = extreme_sample(d[col][sel], dt, float(analysis["block_s"]),
                                                           failed=res.status == "failed", sign=sign)
                row["tension_fatigue_damage_per_year"] = _axial_damage(sc, d["top_tension_N"][sel], row["window_s"])
                if math.isfinite(row["tension_fatigue_damage_per_year"]) and row["tension_fatigue_damage_per_year"] > 0:
                    row["tension_fatigue_life_years"] = 1.0 / row["tension_fatigue_damage_per_year"]
            elif res.status == "failed":
                # failed before the cut: each extreme over the window would have passed the value the run
                # had at its failure, so that value enters as a censored observation (never dropped)
                row["failed_before_cut"] = True
                for name, col, sign, _unit in EXTREMES:
                    row["extremes"][name] = censored_at_failure(float(np.atleast_1d(d[col])[-1]), float(analysis["block_s"]),
                                                                sign=sign)
    return row


def _axial_damage(sc, tension, window_s: float) -> float:
    """Miner's damage per year of the tendon's axial stress T / A_steel (orchestrator.analysis.fatigue;
    the same at every height: the net buoyancy only shifts the mean)."""
    from orchestrator.analysis.fatigue import miner_damage
    return miner_damage(np.asarray(tension, float) / sc.beam_properties().steel_area, window_s)["damage_per_year"]


def run_realisation(data: dict, origin: str, tag: str, folder: str, out_root: str, fmu_dir: str | None,
                    analysis: dict, fmu_dir_given: bool = True, figure: bool = False) -> dict:
    """Run one realisation into ``out_root/runs/<folder>`` (atomically) and return its summary row.
    Runs on a Dask worker; skips a realisation whose folder already exists. A fault of the setup (the
    FMUs, the folders) raises :class:`SetupError`; what the model does (a slack tendon) is a result."""
    from orchestrator.app.runner import run_scenario
    from orchestrator.app.scenario import Scenario
    runs = Path(out_root) / "runs"
    final = runs / folder
    done = final / "summary.json"
    if (row := _read_row(done)) is not None:
        return {**row, "skipped": True}
    if fmu_dir and not Path(fmu_dir).is_dir():
        if fmu_dir_given:
            raise SetupError(f"--fmu-dir {fmu_dir}: not a folder on worker {socket.gethostname()}")
        fmu_dir = None      # the default build of the submitting machine: a remote worker builds its own
    tmp = runs / f".{folder}.partial-{uuid.uuid4().hex[:8]}"
    sc = Scenario(data, origin)
    try:
        runs.mkdir(parents=True, exist_ok=True)
        res = run_scenario(sc, tmp, fmu_dir=fmu_dir, progress=False, log=lambda *_: None)
    except Exception as exc:       # noqa: BLE001 - the FMUs would not load, a folder cannot be written
        shutil.rmtree(tmp, ignore_errors=True)
        return {"setup_error": f"{tag}: {' '.join(str(exc).split()) or type(exc).__name__}"}
    if res.extra.get("setup_failed"):
        # returned, not raised: Dask would retry the task and log each try
        shutil.rmtree(tmp, ignore_errors=True)
        return {"setup_error": f"{tag}: {' '.join(res.message.split())}"}
    from orchestrator.app.api import write_result_files
    write_result_files(tmp, res, figure=figure)      # results.nc (and with --figures summary.png), as `run` writes
    row = _summarise(sc, tag, tmp, res, analysis)
    row["scenario_sha256"] = sc.identity()
    write_json(tmp / "summary.json", row)
    try:
        os.rename(tmp, final)       # atomic: the folder appears complete or not at all
    except OSError:                 # another worker finished the same realisation first
        shutil.rmtree(tmp, ignore_errors=True)
        return {**(_read_row(done) or row), "skipped": True}
    return row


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


def _resummarise(out: Path, r: Realisation, row: dict, analysis: dict) -> dict:
    """The summary of a finished realisation for other ``analysis`` settings (the transient cut, the
    block): from its kept time series, not a new run (a statistic is never labelled with settings it
    was not computed with)."""
    from types import SimpleNamespace
    res = SimpleNamespace(status=row["status"], message=row.get("message", ""), end_time=row["end_time_s"],
                          wall_time=row["wall_time_s"])
    new = {**_summarise(r.scenario, r.tag, out / "runs" / r.folder, res, analysis),
           "worker": row.get("worker", ""), "scenario_sha256": row["scenario_sha256"]}
    write_json(out / "runs" / r.folder / "summary.json", new)
    return new


def _read_row(p: Path) -> dict | None:
    """The summary row in ``p``, or None where it is missing or damaged (not JSON, not an object)."""
    try:
        row = read_json_row(p.read_text())
    except (OSError, ValueError):
        return None
    return row if isinstance(row, dict) else None


def _done(out: Path, r: Realisation) -> dict | None:
    row = _read_row(out / "runs" / r.folder / "summary.json")
    return row if row is not None and row.get("scenario_sha256") == r.scenario.identity() else None


ANALYSIS_VERSION = 6
"""Raised when what a summary holds changes: a rerun then summarises the kept runs again."""


def _slowest_period(sc) -> float:
    """The period [s] of the scenario's slowest natural mode (the pendulum surge), linearised."""
    from orchestrator.reference.modes import natural_modes
    return 1.0 / natural_modes(sc, 1).modes[0].frequency_hz


def _add_psds(out: Path, realisations: list[Realisation], transient: float, segment_s: float, ens: list[dict]) -> None:
    """The Welch PSD of surge, pitch and tension averaged over each sea state's completed realisations
    (segments of ``segment_s``), into ``psd.csv`` (one column per sea state and response, in unit^2/Hz)
    and, per sea state, its peak, resolution and the fraction of the time-domain variance its bins hold."""
    by_state: dict = {}
    for r in realisations:
        row = _done(out, r)
        path = out / "runs" / r.folder / "timeseries.csv"
        if row is None or row["status"] != "completed" or not path.is_file():
            continue
        d = np.genfromtxt(path, delimiter=",", names=True)
        sel = d["time_s"] >= transient
        if np.count_nonzero(sel) < 16:
            continue
        dt = float(np.median(np.diff(d["time_s"])))
        acc = by_state.setdefault((r.scenario.name, r.scenario["tendon"]["model"], r.key["Hs_m"], r.key["Tp_s"]), {})
        for col, n, _ in PSD_RESPONSES:
            p = welch_psd(d[col][sel], dt, segment_s)
            a = acc.setdefault(n, {"f": p.f, "S": [], "var": [], "seg": p.segment_s, "df": p.df})
            if p.f.size == a["f"].size:
                a["S"].append(p.S)
                a["var"].append(float(np.var(d[col][sel])))
    columns: dict = {}
    for g in ens:
        acc = by_state.get((g["case"], g["tendon"], g["Hs_m"], g["Tp_s"]), {})
        for _col, n, unit in PSD_RESPONSES:
            a = acc.get(n)
            g.update({f"{n}_psd_peak_hz": math.nan, f"{n}_psd_segment_s": segment_s, f"{n}_psd_df_hz": math.nan,
                      f"{n}_psd_variance_fraction": math.nan})
            if not a or not a["S"]:
                continue
            S = np.mean(a["S"], axis=0)
            g.update({f"{n}_psd_peak_hz": float(a["f"][1:][np.argmax(S[1:])]), f"{n}_psd_segment_s": a["seg"],
                      f"{n}_psd_df_hz": a["df"],
                      f"{n}_psd_variance_fraction": float(np.sum(S) * a["df"]) / float(np.mean(a["var"]))})
            columns.setdefault("f_Hz", a["f"])
            if columns["f_Hz"].size == a["f"].size:
                columns[f"{g['case']}_{g['tendon']}_hs{g['Hs_m']:g}_tp{g['Tp_s']:g}_{n}_psd_{unit}2_per_Hz"] = S
    if len(columns) > 1:
        names = list(columns)
        atomic_write(out / "psd.csv", lambda tmp: np.savetxt(tmp, np.column_stack([columns[k] for k in names]),
                                                             delimiter=",", header=",".join(names), comments="",
                                                             fmt="%.9g"))


def _exceedance_figures(rows: list[dict], ens: list[dict], folder: Path) -> list[Path]:
    """Per sea state, the exceedance probability of the block maxima of each extreme, empirical against
    each fitted law (``orchestrator.campaigns.figures.plot_exceedance``)."""
    from orchestrator.campaigns.figures import plot_exceedance
    paths = []
    for g in ens:
        key = (g["case"], g["tendon"], g["Hs_m"], g["Tp_s"])
        state = [r for r in rows if (r["case"], r["tendon"], r["Hs_m"], r["Tp_s"]) == key and r.get("extremes")]
        panels = []
        for name, _col, sign, unit in EXTREMES:
            samples = [r["extremes"][name] for r in state if name in r["extremes"]]
            est = g.get("_estimates", {}).get(name)
            if samples and est:
                panels.append((name, sign, unit, samples, est))
        if panels:
            tag = f"{g['case']}_{g['tendon']}_hs{g['Hs_m']:g}_tp{g['Tp_s']:g}"
            tp = f"Tp {g['Tp_s']:g} s" if g["Tp_s"] else "Tp of the spectrum's own peak"
            title = (f"{g['case']}, {g['tendon']} tendon, Hs {g['Hs_m']:g} m, {tp}: block maxima of the "
                     "realisations against each fitted law")
            paths.append(plot_exceedance(title, panels, folder / f"exceedance_{tag}.png"))
    return paths


TRANSIENT_SERIES = ("hull_surge_m", "hull_pitch_rad", "top_tension_N")
"""The responses whose start-up decides the cut (orchestrator/analysis/transient.py)."""


def _detect_transient(out: Path, realisations: list[Realisation]):
    """The start-up's end found in the completed realisations' time series: per sea state on their
    average across seeds, the latest over the sea states (None if no realisation completed)."""
    from orchestrator.analysis.transient import detect_transient
    groups: dict = {}
    for r in realisations:
        row = _done(out, r)
        path = out / "runs" / r.folder / "timeseries.csv"
        if row is not None and row["status"] == "completed" and path.is_file():
            groups.setdefault((r.key["Hs_m"], r.key["Tp_s"]), []).append(np.genfromtxt(path, delimiter=",", names=True))
    best = None
    for runs in groups.values():
        n = min(d.size for d in runs)
        est = detect_transient(runs[0]["time_s"][:n], {c: np.vstack([d[c][:n] for d in runs]) for c in TRANSIENT_SERIES},
                               ramp_time=float(realisations[0].scenario["waves"]["ramp_time"]))
        if best is None or est.cut_s > best.cut_s:
            best = est
    return best


ENSEMBLE_FILES = ("summary.csv", "ensemble_statistics.csv", "psd.csv", "ensemble.json", "runs", "figures")
"""What an ensemble writes into its folder (its manifest lists them; orchestrator/app/ownership.py)."""


def _legacy_ensemble(folder: Path) -> dict | None:
    """The manifest of an ensemble folder an earlier version wrote (before manifests): its
    ``ensemble.json``, or, for one interrupted before writing it, nothing but the ensemble's names with
    ``runs/`` holding realisation folders only."""
    from orchestrator.app.ownership import legacy_manifest
    man = legacy_manifest(folder, "ensemble.json", ("realisations", "transient_s", "completed"), "ensemble",
                          ENSEMBLE_FILES)
    if man is not None:
        return man
    runs = Path(folder) / "runs"
    names = [p.name for p in Path(folder).iterdir() if not p.name.startswith(".")]
    if runs.is_dir() and not runs.is_symlink() and set(names) <= set(ENSEMBLE_FILES) and all(
            p.is_dir() and (p / "summary.json").is_file() for p in runs.iterdir() if not p.name.startswith(".")):
        return {"tool": "tlp-cosim", "kind": "ensemble", "files": list(ENSEMBLE_FILES), "legacy": True,
                "identity": ""}
    return None


def run_ensemble(realisations: list[Realisation], out: Path, workers: int = 2, scheduler: str | None = None,
                 transient: float | str = "auto", retries: int = 2, fmu_dir: str | Path | None = None, log=print,
                 mpm_durations=(10800.0,), retry_failed: bool = True, block: float | str = "auto",
                 figures: bool = False) -> dict:
    """Run the ensemble into ``out`` while holding its lock (one ensemble per folder at a time), after
    checking that the folder is new, empty or an ensemble's (a user's ``summary.csv`` is never replaced);
    see :func:`_run_ensemble` for the rest. Each realisation's folder holds ``results.nc`` as ``run``
    writes it, and with ``figures`` its ``summary.png`` (off by default: about a second of drawing per
    realisation, where the ensemble's own figures summarise them all)."""
    from orchestrator.app.ownership import claimed
    out = Path(out)
    if not realisations:
        raise ValueError("no realisations to run")
    base = realisations[0].scenario
    _check_window(realisations, transient)
    with claimed(out, "ensemble", ENSEMBLE_FILES, f"tlp-cosim ensemble {base.name} ({len(realisations)} realisations)",
                 log, adopt=_legacy_ensemble, describe=f"ensembles of {base.name}"):
        return _run_ensemble(realisations, out, workers, scheduler, transient, retries, fmu_dir, log, mpm_durations,
                             retry_failed, block, figures)


def _check_window(realisations: list[Realisation], transient) -> None:
    """Refuse, before anything runs, an ensemble whose records leave nothing to analyse: the automatic cut
    is never before the sea's ramp (``waves.ramp_time``), a given one must lie inside the record."""
    T = min(float(r.scenario["run"]["duration"]) for r in realisations)
    if transient == "auto":
        ramp = max(float(r.scenario["waves"]["ramp_time"]) for r in realisations)
        if ramp >= T:
            raise ValueError(f"--duration {T:g} s: the sea ramps in over waves.ramp_time = {ramp:g} s, so no part of "
                             f"the records lies past the ramp to analyse; give at least {2 * ramp:g} s (twice the "
                             "ramp), or --transient")
    elif not 0.0 <= float(transient) < T:
        raise ValueError(f"--transient {transient}: must be in [0, duration = {T:g}) s")


def _run_ensemble(realisations: list[Realisation], out: Path, workers: int = 2, scheduler: str | None = None,
                  transient: float | str = "auto", retries: int = 2, fmu_dir: str | Path | None = None, log=print,
                  mpm_durations=(10800.0,), retry_failed: bool = True, block: float | str = "auto",
                  figures: bool = False) -> dict:
    """Run the realisations on Dask (a local cluster of ``workers`` processes, or the cluster at
    ``scheduler``), skipping those already in ``out/runs`` with the same resolved scenario (and, with
    ``retry_failed`` False, those that failed); write ``summary.csv`` (one row per realisation) and
    ``ensemble_statistics.csv`` (one row per sea state), ``psd.csv`` and the exceedance figures. ``block``
    [s] cuts the records for the block maxima ("auto": from the slowest mode, ``block_length``).
    Returns counts and paths. A setup fault in
    any task stops the ensemble with :class:`SetupError`; what was finished is kept."""
    from dask.distributed import Client, LocalCluster, as_completed

    from orchestrator.app import build as _build
    from orchestrator.app.runner import check_fmu_files, ensure_fmus, fmu_paths
    out = Path(out)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    for stale in (out / "runs").glob(".*.partial-*"):      # left by an interrupted run: never complete
        shutil.rmtree(stale, ignore_errors=True)
    given = fmu_dir is not None
    if given:
        if not Path(fmu_dir).is_dir():
            raise SetupError(f"--fmu-dir {fmu_dir}: no such folder")
    else:
        b = realisations[0].scenario["build"]
        fmu_dir = ensure_fmus(_build.BuildConfig(b["tendon_nodes"], b["hull_strips"]), log=log)
    fmu_dir = str(Path(fmu_dir).resolve())
    try:
        check_fmu_files(fmu_paths(Path(fmu_dir), realisations[0].scenario["tendon"]["model"]))
    except (OSError, ValueError) as exc:
        raise SetupError(str(exc)) from None
    # "auto": the workers summarise from the end of the ramp; the cut found in the data replaces it
    auto = transient == "auto"
    transient = float(realisations[0].scenario["waves"]["ramp_time"]) if auto else float(transient)
    slowest = _slowest_period(realisations[0].scenario)
    block_s = block_length(slowest) if block == "auto" else float(block)
    analysis = {"transient_s": transient, "block_s": block_s, "version": ANALYSIS_VERSION}
    todo, skipped, retried, resummarised = [], 0, 0, 0
    for r in realisations:
        row = _done(out, r)
        folder = out / "runs" / r.folder
        if row is None and folder.is_dir():
            # its name holds its scenario's hash: a folder without a readable summary is a damaged one
            log(f"ensemble: note: {folder / 'summary.json'} is missing or damaged: that realisation runs again")
            shutil.rmtree(folder, ignore_errors=True)
        if row is None or (retry_failed and row.get("status") == "failed"):
            if row is not None:
                shutil.rmtree(out / "runs" / r.folder, ignore_errors=True)
                retried += 1
            todo.append(r)
        else:
            skipped += 1
            if row.get("analysis") != analysis:
                _resummarise(out, r, row, analysis)
                resummarised += 1
    log(f"ensemble: {len(realisations)} realisations, {skipped} already done, {len(todo)} to run"
        + (f" ({retried} failed before, retried)" if retried else "")
        + (f"; {resummarised} summarised again (--transient {transient:g}, block {block_s:g} s)"
           if resummarised else ""))
    cluster = None
    t0 = time.perf_counter()
    if todo:
        if scheduler:
            try:
                client = Client(scheduler, timeout="10s")
            except (OSError, TimeoutError) as exc:
                raise SetupError(f"--scheduler {scheduler}: cannot connect ({type(exc).__name__}: "
                                 f"{' '.join(str(exc).split())[:200]})") from None
        else:
            # no more processes than realisations to run or cores to run them on
            n_workers = max(1, min(int(workers), len(todo), os.cpu_count() or 1))
            if n_workers < workers:
                log(f"ensemble: {n_workers} worker{'s' if n_workers > 1 else ''} for {len(todo)} realisation"
                    f"{'s' if len(todo) > 1 else ''} on {os.cpu_count()} cores (--workers {workers})")
            cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                   dashboard_address=":0", silence_logs=40)
            client = Client(cluster)
        try:
            futs = [client.submit(run_realisation, r.scenario.data, r.scenario.origin, r.tag, r.folder,
                                  str(out.resolve()), fmu_dir, analysis, given, figures,
                                  key=f"tlp-{r.tag}-{uuid.uuid4().hex[:6]}", retries=retries, pure=False)
                    for r in todo]
            done = 0
            for fut in as_completed(futs):
                done += 1
                try:
                    row = fut.result()
                except Exception as exc:    # noqa: BLE001 - the task's worker died more than `retries` times
                    row, note = None, f"lost: {type(exc).__name__}: {exc}"
                if row is not None and "setup_error" in row:
                    for f in futs:
                        f.cancel()
                    raise SetupError(row["setup_error"])
                if row is not None:
                    note = f"{row['status']} at t = {row['end_time_s']:g} s, {row['wall_time_s']:.0f} s wall"
                el = time.perf_counter() - t0
                log(f"[{done}/{len(todo)}] {note}; {el:.0f} s elapsed, "
                    f"ETA {el / done * (len(todo) - done):.0f} s")
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    found = _detect_transient(out, realisations)
    if found is not None:
        log(f"ensemble: {found.describe()}")
        if not found.reliable and auto:
            log(f"ensemble: warning: the start-up may last beyond {found.bound_s:.0f} s, half of each record; the "
                f"statistics are taken from {found.cut_s:.0f} s. Runs of at least {2 * found.record_s:.0f} s, or "
                f"--transient with a cut you trust, decide it")
        if auto and found.cut_s != transient:
            transient = found.cut_s
            analysis = {**analysis, "transient_s": transient}
            for r in realisations:
                row = _done(out, r)
                if row is not None and row.get("analysis") != analysis:
                    _resummarise(out, r, row, analysis)
        elif not auto and transient < found.cut_s:
            log(f"ensemble: warning: --transient {transient:g} s is shorter than the start-up found in the data "
                f"({found.cut_s:.0f} s): the statistics include part of it; rerun with --transient "
                f"{found.cut_s:.0f} or auto (the runs are kept and only summarised again)")
    rows = []
    for r in realisations:
        row = _done(out, r)
        if row is not None:
            rows.append(row)
        else:
            rows.append({"tag": r.tag, "case": r.scenario.name, "tendon": r.scenario["tendon"]["model"],
                         **r.key, "status": "lost", "message": "no result (its worker died repeatedly)"})
    write_csv(out / "summary.csv", rows, SUMMARY_COLUMNS)
    duration = float(realisations[0].scenario["run"]["duration"]) - transient
    kept = [r for r in rows if r["status"] != "lost"]
    if block_s > duration:
        log(f"ensemble: warning: blocks of {block_s:g} s are longer than the analysed {duration:g} s of each run: "
            f"no block maxima; run longer realisations or give --block")
    figures: list = []
    ens = ensemble_statistics(kept, duration, mpm_durations)
    if ens:
        segment = psd_segment(duration, slowest)
        _add_psds(out, realisations, transient, segment, ens)
        figures = _exceedance_figures(kept, ens, out / "figures")
        for line in extremes_table(ens, mpm_durations):
            log(line)
        for g in ens:
            g.pop("_estimates", None)
        write_csv(out / "ensemble_statistics.csv", ens)
    info = {"realisations": len(realisations), "skipped": skipped, "ran": len(todo), "retried": retried,
            "resummarised": resummarised, "transient_s": float(transient), "transient_auto": auto,
            "block_s": block_s, "slowest_period_s": slowest,
            "transient_detected_s": None if found is None else found.cut_s,
            "transient_detection_reliable": None if found is None else found.reliable,
            "transient_method": None if found is None else found.method,
            "transient_per_series_s": None if found is None else found.per_statistic,
            "transient_at_half_record_bound": None if found is None else list(found.at_bound),
            "transient_message": None if found is None else found.describe(),
            "completed": sum(r["status"] == "completed" for r in rows),
            "failed": sum(r["status"] == "failed" for r in rows), "lost": sum(r["status"] == "lost" for r in rows),
            "wall_time_s": time.perf_counter() - t0, "workers": workers if not scheduler else scheduler,
            "summary": str(out / "summary.csv"), "statistics": str(out / "ensemble_statistics.csv"),
            "figures": [str(p) for p in figures]}
    write_json(out / "ensemble.json", info)
    return info
