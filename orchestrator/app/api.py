"""The Python API: what a notebook user reaches for. ``tlp-cosim run`` is a thin layer over it.

    import orchestrator as tlp

    sc = tlp.scenario("case1", waves={"Hs": 6.0}, run={"duration": 200.0})
    res = tlp.run(sc, "results/case1-hs6")          # or tlp.run("case1", ...)
    res.timeseries                                   # pandas DataFrame, index time_s, SI columns
    res.dataset                                      # xarray Dataset: units, tendon nodes, scenario
    res.plot()                                       # draws summary.png (and tendon_loads.png), returns its path
    res.status, res.message, res.scenario, res.diagnostics

    tlp.open_results("results/case1-hs6")            # the same object from a folder written earlier
    tlp.run_many([sc1, sc2], "results/batch")        # several, one folder each

Every run writes ``timeseries.csv``, ``run.json``, ``results.nc`` (orchestrator.app.result_dataset)
and ``summary.png`` (orchestrator.app.run_figure) into its folder. A folder that holds a run of
another scenario is not overwritten unless ``overwrite=True``.
"""
from __future__ import annotations

import json
import math
import shutil
from functools import cached_property
from pathlib import Path

from orchestrator.app.runner import RESULT_FILES, default_out_dir, run_scenario
from orchestrator.app.scenario import Scenario, load_scenario, scenario_from_data
from orchestrator.engine.observers import face_crossing_warnings

__all__ = ["scenario", "run", "run_many", "open_results", "Results", "check_out_dir"]


def scenario(source: str | Scenario | dict = "case1", **sections) -> Scenario:
    """A resolved scenario: a preset name, a TOML file, a dict ({section: {key: value}}) or a Scenario,
    with ``sections`` ({key: value} per section, e.g. ``waves={"Hs": 6}``) laid over it; every value
    checked as for the command line."""
    if isinstance(source, Scenario):
        sc = source
    elif isinstance(source, dict):
        sc = scenario_from_data(_plain(source), "dict")
    else:
        sc = load_scenario(str(source))
    if not sections:
        return sc
    data = {s: dict(v) for s, v in sc.data.items()}
    for s, values in sections.items():
        if s not in data:
            raise ValueError(f"unknown section {s!r}: allowed {', '.join(data)}")
        if not isinstance(values, dict):
            raise ValueError(f"section {s!r}: give its keys as a dict, not {type(values).__name__}")
        data[s].update(_plain(values))
    return scenario_from_data(data, sc.origin)


def _plain(values):
    """numpy scalars (a seed of ``np.int64``, an Hs of ``np.float64``) as the Python numbers they are, so
    that the strict types take them; anything else as it is (a numpy bool stays refused as a number)."""
    import numpy as np
    if isinstance(values, dict):
        return {k: _plain(v) for k, v in values.items()}
    if isinstance(values, (np.integer, np.floating)):
        return values.item()
    return values


def run_identity(sc: Scenario, solver: str) -> str:
    """What a run folder's results are of: the resolved scenario and the solver."""
    return f"{solver}:{sc.identity()}"


def check_out_dir(out: Path, sc: Scenario, overwrite: bool = False, solver: str = "cosim",
                  writes=RESULT_FILES) -> dict | None:
    """Refuse a result folder that holds anything this tool did not write there, or the results of another
    run (other scenario settings or another solver) unless ``overwrite`` (then only the files that run
    wrote are replaced): no run silently replaces another, or a user's file. A rerun of the same scenario
    into its folder is allowed (it writes the same results). Returns the folder's manifest (None if new)."""
    from orchestrator.app.ownership import check_owned, legacy_manifest

    def adopt(folder):
        solver_of = {"cosimulation": "cosim", "monolithic": "monolithic"}
        return legacy_manifest(folder, "run.json", ("scenario_sha256", "versions", "status"), "run", RESULT_FILES,
                               lambda d: f"{solver_of.get(d.get('solver'), d.get('solver'))}:{d['scenario_sha256']}")
    return check_owned(Path(out), "run", writes=writes, identity=run_identity(sc, solver), overwrite=overwrite,
                       adopt=adopt)


def _check_bool(name: str, value) -> bool:
    if not isinstance(value, bool):
        raise TypeError(f"{name}={value!r}: must be True or False")
    return value


def _check_points(points) -> list[float] | None:
    """The ``elevation_at`` positions [m], checked before any run."""
    import numpy as np
    if points is None:
        return None
    try:
        pts = [float(y) for y in np.atleast_1d(np.asarray(points, dtype=float))]
    except (TypeError, ValueError):
        raise ValueError(f"elevation_at {points!r}: give positions y [m] as numbers") from None
    if not pts or not all(math.isfinite(y) for y in pts):
        raise ValueError(f"elevation_at {points!r}: give finite positions y [m]")
    return pts


class Results:
    """The results of one run, read lazily from its folder."""

    def __init__(self, folder: Path, result=None):
        self.folder = Path(folder)
        self._result = result
        self.warnings: list[str] = []

    def __repr__(self):
        return f"Results({str(self.folder)!r}, status={self.status!r}, end_time_s={self.end_time_s:g})"

    @cached_property
    def run_json(self) -> dict:
        p = self.folder / "run.json"
        if not p.is_file():
            raise FileNotFoundError(f"{self.folder}: no run.json (not a result folder)")
        try:
            doc = json.loads(p.read_text())
        except (UnicodeDecodeError, ValueError) as exc:
            raise ValueError(f"{p}: not a run.json of this tool ({type(exc).__name__}: {exc})") from None
        if not isinstance(doc, dict) or "status" not in doc or "scenario" not in doc:
            raise ValueError(f"{p}: not a run.json of this tool (it holds no status and scenario)")
        return doc

    @property
    def status(self) -> str:
        """completed, failed or interrupted."""
        return self.run_json["status"]

    @property
    def message(self) -> str:
        return self.run_json.get("message", "")

    @property
    def end_time_s(self) -> float:
        return float(self.run_json.get("end_time_s", math.nan))

    @property
    def scenario(self) -> Scenario:
        """The resolved scenario the run used."""
        return scenario_from_data(self.run_json["scenario"], str(self.folder / "run.json"))

    @property
    def diagnostics(self) -> dict:
        return self.run_json.get("diagnostics", {})

    @cached_property
    def timeseries(self):
        """``timeseries.csv`` as a pandas DataFrame indexed by ``time_s`` [s]; columns in SI units, named
        with them (``hull_surge_m``, ``top_tension_N`` ...)."""
        from orchestrator.app.result_dataset import read_timeseries
        ts = read_timeseries(self.folder)
        if ts is None:
            raise FileNotFoundError(f"{self.folder}: no timeseries.csv")
        return ts

    @cached_property
    def dataset(self):
        """The run as an xarray Dataset: every column with units and a description, the tendon's nodes over
        time (with ``run.shape_interval``), the scenario in the attributes."""
        from orchestrator.app.result_dataset import build_dataset
        return build_dataset(self.folder)

    def to_netcdf(self, path: Path | None = None) -> Path:
        """Write the dataset to ``path`` (default ``results.nc`` in the folder)."""
        from orchestrator.app.result_dataset import write_netcdf
        return write_netcdf(self.folder, path)

    def elevation_at(self, points) -> "object":
        """The wave elevation [m] at positions ``points`` (y [m] along the waves) at the run's output times,
        as a DataFrame indexed by ``time_s`` with a column ``eta_y<y>m_m`` per point. The sea is the
        run's own, rebuilt from its scenario by the same wave code the FMUs carry (bit for bit the
        same components, phases and ramp), so any point can be asked for after the run."""
        import numpy as np
        import pandas as pd

        from fmus.waves.sea_parameters import make_wave_field
        pts = [float(y) for y in np.atleast_1d(points)]
        if not pts or not all(np.isfinite(pts)):
            raise ValueError(f"elevation points {points!r}: give finite positions y [m]")
        field = make_wave_field(self.scenario.waves_parameters())
        t = self.timeseries.index.to_numpy(float)
        return pd.DataFrame({f"eta_y{y:.10g}m_m": field.elevation(y, t) for y in pts}, index=self.timeseries.index)

    def plot(self, path: Path | None = None) -> Path:
        """Draw the summary figure (surge, pitch, tension, elevation and their PSDs) to ``path`` (default
        ``summary.png`` in the folder) and, with tendon snapshots, ``tendon_loads`` beside it (the
        envelopes of tension and bending moment along the tendon, and the fatigue damage); returns the
        summary's path."""
        from orchestrator.app.run_figure import plot_summary
        sc = self.scenario
        if path is None:
            return self._plot_into_folder()
        try:
            from orchestrator.reference.modes import natural_modes
            slowest = 1.0 / natural_modes(sc, 1).modes[0].frequency_hz
        except Exception:      # noqa: BLE001 - a scenario without a taut equilibrium: default segments
            slowest = 0.0
        free = sc["run"]["forcing"] == "none"
        sea = "no waves" if free else f"waves on {sc['run']['forcing']}, Hs {sc['waves']['Hs']:g} m, seed {sc['waves']['seed']}"
        title = f"{sc.name}, {sc['tendon']['model']} tendon, {sea}: {self.status} at t = {self.end_time_s:g} s"
        # a free vibration is analysed whole; a sea from the end of its ramp
        out = plot_summary(self.timeseries, path or self.folder / "summary.png", title,
                           start_s=0.0 if free else float(sc["waves"]["ramp_time"]), slowest_period_s=slowest,
                           slack_margin_N=0.0)
        ds = self.dataset
        if "tendon_effective_tension_min_N" in ds and ds.sizes.get("shape_time_s", 0) >= 2:
            from orchestrator.app.run_figure import plot_tendon_loads
            plot_tendon_loads(ds, Path(out).with_name("tendon_loads" + Path(out).suffix), title)
        return out

    def _plot_into_folder(self) -> Path:
        """:meth:`plot` to the folder's own ``summary.png``: under the folder's lock where a command owns it
        (a run may be publishing), never over a figure of that name the tool did not write, and listed in
        its manifest."""
        from orchestrator.app.ownership import FolderLock, add_to_manifest, read_manifest
        from orchestrator.app.runner import OutDirError
        names = ("summary.png", "tendon_loads.png")

        def check(man) -> None:
            owned = set(man["files"]) if man else set()
            foreign = [n for n in names if n not in owned and ((self.folder / n).exists()
                                                               or (self.folder / n).is_symlink())]
            if foreign:
                raise OutDirError(f"{self.folder / foreign[0]}: exists and this tool did not write it: give the "
                                  "figure another file (--out, plot(path)) or move it away (nothing was changed)")
        if read_manifest(self.folder) is None:  # a run's private folder before it is published, or a user's copy
            check(None)
            return self.plot(self.folder / "summary.png")
        with FolderLock(self.folder, f"tlp-cosim plot {self.folder}"):
            check(read_manifest(self.folder))
            out = self.plot(self.folder / "summary.png")
            add_to_manifest(self.folder, [n for n in names if (self.folder / n).exists()])
        return out


def run(source: str | Scenario | dict = "case1", out: str | Path | None = None, *, overwrite: bool = False,
        progress: bool = False, fmu_dir: str | Path | None = None, solver: str = "cosim", figure: bool = True,
        elevation_at=None, log=None, **sections) -> Results:
    """Run a scenario (see :func:`scenario` for ``source`` and ``sections``) into ``out`` (default
    ``results/<scenario>_<tendon>_<forcing>_hs<Hs>_seed<seed>-<hash>``) and return its :class:`Results`. A
    run that breaks a model assumption returns its results up to there with ``status == "failed"``.
    ``elevation_at``: positions y [m] whose wave elevation is written to ``elevation.csv`` (and
    ``results.nc``).

    The folder is locked while the run writes it; the run writes into a private folder beside it and
    moves its files in when it completes or stops, so that a refused or crashed run leaves the earlier
    results as they were (docs/reliability.md)."""
    from orchestrator.app.ownership import (FolderLock, deferred_interrupt, private_folder, publish,
                                            remove_stale_partials)
    _check_bool("overwrite", overwrite)
    _check_bool("figure", figure)
    points = _check_points(elevation_at)
    say = log or (lambda *_: None)
    sc = scenario(source, **sections)
    out = Path(out) if out is not None else default_out_dir(sc, solver)
    from orchestrator.app.limits import physical_limit_warnings
    limits = physical_limit_warnings(sc)     # computed before the run; in run.json and among the warnings
    with FolderLock(out, f"tlp-cosim run {sc.name} (solver {solver})") as lock:
        for note in lock.notes:
            say(f"note: {note}")
        skip = ({"elevation.csv"} if points is None else set()) | (set() if figure else {"summary.png", "tendon_loads.png"})
        previous = check_out_dir(out, sc, overwrite, solver, writes=[n for n in RESULT_FILES if n not in skip])
        remove_stale_partials(out)
        tmp = private_folder(out)
        try:
            res = run_scenario(sc, tmp, solver=solver, fmu_dir=fmu_dir, progress=progress, log=say)
            if res.extra.get("setup_failed"):
                # the FMUs would not load: a fault of the setup, and nothing in the folder is replaced
                from orchestrator.app.ownership import read_manifest
                from orchestrator.app.runner import FmuLoadError
                if res.status == "interrupted":
                    raise KeyboardInterrupt
                kept = f"; the earlier results in {out} are kept" if read_manifest(out) else ""
                raise FmuLoadError(f"{' '.join(res.message.split())}{kept}")
            # a Ctrl-C now would lose the rows the run kept: it waits until they are in place
            with deferred_interrupt():
                _post_process(Results(tmp, res), points, figure)
                publish(tmp, out, "run", run_identity(sc, solver), previous=previous,
                        describe=f"{sc.name}, {sc['tendon']['model']} tendon, {solver}, scenario {sc.identity()[:12]}")
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    res.out_dir = out
    results = Results(out, res)
    results.warnings.extend(limits)
    life = (results.run_json.get("fatigue") or {}).get("life_years")
    if life is not None and life < DESIGN_LIFE_YEARS:
        f = results.run_json["fatigue"]
        results.warnings.append(f"fatigue: a damage of {f['damage_per_year']:.4g} per year in this sea state, a life of "
                                f"{_duration_text(life)} ({f['sn_curve']}; {f['stress']}), below a design life of "
                                f"{DESIGN_LIFE_YEARS:g} years")
    if (out / "timeseries.csv").is_file():
        results.warnings.extend(slack_warnings(results.timeseries))
        results.warnings.extend(pitch_warnings(results.timeseries))
    results.warnings.extend(face_crossing_warnings(res.extra.get("face_crossings")))
    if res.status == "failed" and "tendon slack" in res.message:
        results.warnings.append(slack_explanation(sc))
    for w in results.warnings:
        say(f"warning: {w}")
    return results


DESIGN_LIFE_YEARS = 20.0
"""A run whose fatigue life in its sea state is shorter is warned about (TLP tendons are designed for 20-30
years, with a safety factor of 10 on the damage: DNV-OS-C105)."""


def _duration_text(years: float) -> str:
    if years >= 1.0:
        return f"{years:.3g} years"
    hours = years * 365.25 * 24
    return f"{hours / 24:.3g} days" if hours >= 48 else f"{hours:.3g} hours"


def write_result_files(folder: Path, res, figure: bool = True) -> None:
    """The files a run's folder holds beside its time series, as ``run`` writes them: ``results.nc`` and,
    with ``figure``, ``summary.png`` (for the realisations of ``ensemble`` and the runs of ``reproduce``)."""
    _post_process(Results(Path(folder), res), None, figure)


def _post_process(results: Results, points, figure: bool) -> None:
    """The files drawn from a run's time series, in its (private) folder."""
    if not (results.folder / "timeseries.csv").is_file():
        return
    if points is not None:
        results.elevation_at(points).to_csv(results.folder / "elevation.csv", float_format="%.10g")
    results.to_netcdf()
    if figure and len(results.timeseries) >= 2:
        results.plot()


SLACK_WARNING_FRACTION = 0.1
"""A run whose least top tension falls below this share of its initial (static) tension is warned
about: the tendon came near slack, where the model stops (docs/model-decisions.md)."""


def slack_warnings(ts) -> list[str]:
    """The warning for a tension that came near slack, or none."""
    if "top_tension_N" not in ts or len(ts) < 2:
        return []
    T = ts["top_tension_N"]
    static = float(T.iloc[0])
    low = float(T.min())
    if static > 0 and low < SLACK_WARNING_FRACTION * static:
        return [f"the top tension came down to {low:.4g} N at t = {float(T.idxmin()):g} s, "
                f"{100 * low / static:.1f} % of its initial {static:.4g} N: near slack"]
    return []


PITCH_WARNING_RAD = math.pi / 4
"""A run whose hull pitched beyond this is warned about: far outside the paper's small-angle assumption
(the model's geometry stays exact up to ``hull.max_pitch``)."""


def pitch_warnings(ts) -> list[str]:
    """The warning for a hull that pitched beyond ``PITCH_WARNING_RAD``, or none."""
    if "hull_pitch_rad" not in ts or len(ts) < 2:
        return []
    p = ts["hull_pitch_rad"].abs()
    top = float(p.max())
    if top > PITCH_WARNING_RAD:
        return [f"the hull pitched to {top:.3g} rad ({math.degrees(top):.0f} deg) at t = {float(p.idxmax()):g} s, "
                f"beyond {math.degrees(PITCH_WARNING_RAD):.0f} deg: far outside the paper's small-angle "
                "assumption (the exact geometry goes on to hull.max_pitch)"]
    return []


def slack_explanation(sc) -> str:
    """Why a tendon goes slack in this scenario's sea, in numbers: the tension at rest, upright and at
    the equilibrium, against the buoyancy's change per metre of elevation (the paper's hydrostatic eta)."""
    from fmus.hull.equilibrium import stable_equilibrium
    from fmus.hull.hydrostatics import hydrostatics
    hp = sc.hull_properties()
    L = sc["tendon"]["length"]
    eq = stable_equilibrium(hp, L)
    upright = hydrostatics(hp, L, 0.0).buoyancy - hp.mass * hp.g
    per_m = hp.water_density * hp.g * hp.volume_factor * hp.section_area
    return (f"the tendon went slack: its tension at rest is {eq.tension / 1e6:.3g} MN at the pitch equilibrium "
            f"({upright / 1e6:.3g} MN upright), and the hull's buoyancy changes by {per_m / 1e6:.3g} MN per metre "
            f"of surface elevation (the paper's hydrostatic eta): a trough of {max(upright, 0.0) / per_m:.2g} m "
            "under the upright hull removes its tension (docs/model-decisions.md)")


def run_many(scenarios, out_root: str | Path, **kwargs) -> list[Results]:
    """Run each scenario (anything :func:`scenario` takes) into ``out_root/<i>_<name>``, one after the
    other; the same keywords as :func:`run`. For many seeds on several cores, ``tlp-cosim ensemble``."""
    if isinstance(scenarios, (str, Path, dict, Scenario)):
        scenarios = [scenarios]          # one scenario, not the characters of its name
    out_root = Path(out_root)
    return [run(s, out_root / f"{i:03d}_{scenario(s).name}", **kwargs) for i, s in enumerate(scenarios)]


def open_results(folder: str | Path) -> Results:
    """The :class:`Results` of a folder written by a run."""
    r = Results(Path(folder))
    r.run_json              # a folder that is not a run's says so now
    return r
