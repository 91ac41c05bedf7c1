"""A run's results as one self-describing dataset: ``results.nc`` (netCDF), opened by xarray or any
netCDF reader without our documentation.

What it holds:

* every column of ``timeseries.csv`` on the ``time_s`` coordinate, each with ``units`` and
  ``long_name`` (``orchestrator.engine.outputs.COLUMN_DOC``);
* the hinge's height in the z-up-from-the-mean-water-level convention of OpenFAST and OrcaFlex
  (``hinge_z_mwl_m`` = hinge height above the sea floor - water depth), beside our x-up-from-the-sea-
  floor columns;
* with ``run.shape_interval``, the tendon's node positions on (``shape_time_s``, ``node``):
  ``tendon_height_m`` and ``tendon_lateral_m``;
* the resolved scenario in the attributes: whole, as TOML (``scenario_toml``), and key by key
  (``scenario.hull.length`` ...), with the status, the message and the scenario's SHA-256.

netCDF 3 (scipy's writer, no HDF5 library needed): every reader opens it.
"""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from orchestrator.app import toml_io
from orchestrator.engine.outputs import COLUMN_DOC

__all__ = ["read_timeseries", "read_tendon_shape", "build_dataset", "write_netcdf", "column_meta"]

_UNIT = re.compile(r"\[([^\]]+)\]\s*$")


def column_meta(probe_height: float) -> dict:
    """{column: (units, long_name)} of ``timeseries.csv`` for a run with this probe height [m]."""
    out = {}
    for name, doc in COLUMN_DOC:
        col = name.format(probe=f"{probe_height:g}")
        m = _UNIT.search(doc)
        unit = m.group(1) if m else "1"
        out[col] = (unit.replace("m/s", "m s-1") if unit == "m/s" else unit, _UNIT.sub("", doc).strip())
    return out


def read_timeseries(folder: Path):
    """``timeseries.csv`` of a result folder as a pandas DataFrame indexed by ``time_s`` (None if absent)."""
    import pandas as pd
    path = Path(folder) / "timeseries.csv"
    if not path.is_file():
        return None
    return pd.read_csv(path).set_index("time_s")


def read_tendon_shape(folder: Path):
    """``tendon_shape.csv`` as arrays (times [s], node numbers, heights [m], lateral [m]) on a (time, node)
    grid, or None."""
    path = Path(folder) / "tendon_shape.csv"
    if not path.is_file():
        return None
    d = np.genfromtxt(path, delimiter=",", names=True)
    if d.size == 0:
        return None
    d = np.atleast_1d(d)
    times = np.unique(d["time_s"])
    nodes = np.unique(d["node"]).astype(int)
    shape = (times.size, nodes.size)
    if d.size != shape[0] * shape[1]:
        return None                     # an interrupted write: not a full grid
    order = np.lexsort((d["node"], d["time_s"]))
    return times, nodes, d["height_m"][order].reshape(shape), d["lateral_m"][order].reshape(shape)


def _flat(prefix: str, data: dict) -> dict:
    out = {}
    for section, values in data.items():
        for k, v in values.items():
            out[f"{prefix}.{section}.{k}"] = int(v) if isinstance(v, bool) else v
    return out


def build_dataset(folder: Path):
    """The xarray Dataset of a result folder (``timeseries.csv``, ``tendon_shape.csv``, ``run.json``)."""
    import xarray as xr
    folder = Path(folder)
    run = json.loads((folder / "run.json").read_text()) if (folder / "run.json").is_file() else {}
    sc = run.get("scenario", {})
    probe = float(sc.get("tendon", {}).get("probe_height", 282.0))
    meta = column_meta(probe)
    ts = read_timeseries(folder)
    ds = xr.Dataset()
    if ts is not None:
        ds = ds.assign_coords(time_s=("time_s", ts.index.to_numpy(float), {"units": "s", "long_name": "time"}))
        for col in ts.columns:
            unit, what = meta.get(col, ("1", col))
            ds[col] = ("time_s", ts[col].to_numpy(float), {"units": unit, "long_name": what})
        if "hull_heave_m" in ts and sc:
            z = ts["hull_heave_m"].to_numpy(float) + sc["tendon"]["length"] - sc["hull"]["water_depth"]
            ds["hinge_z_mwl_m"] = ("time_s", z, {"units": "m", "long_name": "height of the hinge above the mean "
                                                 "water level (z up from the MWL, as OpenFAST and OrcaFlex)"})
    shape = read_tendon_shape(folder)
    if shape is not None:
        times, nodes, h, y = shape
        ds = ds.assign_coords(shape_time_s=("shape_time_s", times, {"units": "s", "long_name": "time of a tendon snapshot"}),
                              node=("node", nodes, {"long_name": "tendon node, 1 above the anchor"}))
        ds["tendon_height_m"] = (("shape_time_s", "node"), h, {"units": "m", "long_name": "node height above the sea floor"})
        ds["tendon_lateral_m"] = (("shape_time_s", "node"), y, {"units": "m", "long_name": "node lateral displacement"})
    ds.attrs.update({"title": f"tlp-cosim run {sc.get('scenario', {}).get('name', folder.name)}",
                     "source": "tlp-cosim (co-simulation of a tension leg platform from FMI 2.0 components)",
                     "status": run.get("status", "unknown"), "message": run.get("message", ""),
                     "end_time_s": float(run.get("end_time_s", np.nan)),
                     "scenario_sha256": run.get("scenario_sha256", ""),
                     "coordinates_convention": "x up from the sea floor, y along the waves; hinge_z_mwl_m gives "
                                               "the height in z up from the mean water level",
                     "scenario_toml": toml_io.dumps(sc) if sc else ""})
    ds.attrs.update(_flat("scenario", sc))
    return ds


def write_netcdf(folder: Path, path: Path | None = None) -> Path:
    """Write ``results.nc`` (or ``path``) from a result folder; returns its path."""
    folder = Path(folder)
    path = Path(path) if path is not None else folder / "results.nc"
    tmp = path.with_name(f".{path.name}.tmp")
    build_dataset(folder).to_netcdf(tmp, engine="scipy", format="NETCDF3_64BIT")
    tmp.replace(path)
    return path
