"""A run's record beside its time series: ``run.json`` (status, scenario, seed, versions, diagnostics)."""
from __future__ import annotations

import platform
from pathlib import Path

import numpy as np

from orchestrator.app.atomic import write_json

__all__ = ["versions", "write_run_json", "applied_sea_of"]


def versions() -> dict:
    import fmpy
    import pythonfmu
    import scipy
    from importlib.metadata import PackageNotFoundError, version
    try:
        own = version("tlp-cosim")
    except PackageNotFoundError:
        own = "unknown"
    return {"tlp-cosim": own, "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "fmpy": fmpy.__version__, "pythonfmu": pythonfmu.__version__,
            "platform": platform.platform()}


def applied_sea_of(scenario) -> dict | None:
    """The sea as the wave code made it for the run (the resolved Tp and gamma, a table's own Hs; calm,
    Hs 0, in free vibration, whatever ``waves.Hs`` says; fmus/waves), with ``forcing``."""
    from fmus.waves.sea_parameters import applied_sea
    try:
        return {**applied_sea(scenario.waves_parameters()), "forcing": scenario["run"]["forcing"]}
    except (KeyError, ValueError):
        return None


def _limits(scenario, folder: Path) -> dict:
    """``physical_limits`` (the warnings of orchestrator/app/limits.py) and ``fatigue`` (the damage rate, the
    life and the S-N curve of the run's top tension), for run.json."""
    from orchestrator.app.limits import fatigue_life, physical_limit_warnings
    out = {"physical_limits": physical_limit_warnings(scenario), "fatigue": None}
    ts = folder / "timeseries.csv"
    if ts.is_file():
        try:
            d = np.genfromtxt(ts, delimiter=",", names=True)
            out["fatigue"] = fatigue_life(scenario, np.atleast_1d(d["time_s"]), np.atleast_1d(d["top_tension_N"]))
        except (ValueError, KeyError, IndexError):
            pass
    return out


def write_run_json(path: Path, scenario, result) -> None:
    """``run.json`` for ``result`` (a :class:`~orchestrator.engine.run_loop.RunResult`) of ``scenario``."""
    doc = {"status": result.status, "message": result.message, "end_time_s": result.end_time,
           "wall_time_s": result.wall_time, "scenario": scenario.data, "origin": scenario.origin,
           "seed": scenario["waves"]["seed"], "versions": versions(), "diagnostics": result.diagnostics,
           "timing_s": result.timing, "columns": result.columns, "scenario_sha256": scenario.identity(),
           "applied_sea": applied_sea_of(scenario), **_limits(scenario, Path(path).parent), **result.extra}
    # whole or not at all (a full disk, a kill while writing): a private temporary file moved in
    write_json(path, doc, indent=2)
