"""Stochastic ensembles: many sea realisations and sea states, each an independent co-simulation on a
Dask worker, with response statistics across realisations and extreme-value fits. This module runs
them; the grid (``ensemble_grid``), a realisation's summary row (``ensemble_rows``), the statistics
across realisations (``ensemble_statistics``) and the figures (``ensemble_figures``) have modules of
their own.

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
from pathlib import Path

import numpy as np

from orchestrator.app.atomic import atomic_write, read_json_row, write_csv, write_json
from orchestrator.analysis.extreme_samples import block_length
from orchestrator.analysis.extremes import gumbel_fit  # noqa: F401 - re-exported
from orchestrator.analysis.response_statistics import psd_segment, welch_psd
# the ensemble's jobs, each in a module of its own; re-exported, since they are the ensemble's API
from orchestrator.campaigns.ensemble_figures import _exceedance_figures
from orchestrator.campaigns.ensemble_grid import MAX_REALISATIONS, Realisation, expand, parse_list
from orchestrator.campaigns.ensemble_rows import EXTREMES, SUMMARY_COLUMNS, _summarise  # noqa: F401 - re-exported
from orchestrator.campaigns.ensemble_statistics import ensemble_statistics, extremes_table

__all__ = ["Realisation", "parse_list", "expand", "run_realisation", "run_ensemble", "ensemble_statistics",
           "extremes_table", "gumbel_fit", "SUMMARY_COLUMNS", "EXTREMES", "SetupError", "MAX_REALISATIONS"]


# the responses whose ensemble-averaged PSD is reported
PSD_RESPONSES = [("hull_surge_m", "surge_m", "m"), ("hull_pitch_rad", "pitch_rad", "rad"),
                 ("top_tension_N", "tension_N", "N")]



class SetupError(RuntimeError):
    """A fault of the ensemble's setup (FMUs that do not load, a folder a worker cannot see): no
    realisation can run, so the ensemble stops instead of recording each as failed."""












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
    from orchestrator.app.warmup import warm_for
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
    # once here, not in every worker at the same time
    warm_for([r.scenario for r in realisations[:1]], fmu_dir, log=log)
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
