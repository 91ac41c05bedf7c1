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
  (``scenario_hull_length`` ...: CF attribute names are letters, digits and underscores), with the
  status, the message and the scenario's SHA-256;
* CF-1.8 (``Conventions``, ``title``, ``source``, ``history``; no fill value on a coordinate), checked
  with the IOOS compliance-checker in the tests.

netCDF 3 (scipy's writer, no HDF5 library needed): every reader opens it.
"""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from orchestrator.app.atomic import atomic_write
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
    try:
        ts = pd.read_csv(path)
    except (pd.errors.EmptyDataError, pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not a time series of this tool ({' '.join(str(exc).split())})") from None
    if "time_s" not in ts.columns:
        raise ValueError(f"{path}: not a time series of this tool (no time_s column)")
    return ts.set_index("time_s")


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
            out[f"{prefix}_{section}_{k}"] = int(v) if isinstance(v, bool) else v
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
    if ts is not None and "top_tension_N" in ts and sc:
        _add_loads(ds, ts, sc, shape)
    el = folder / "elevation.csv"
    if el.is_file() and ts is not None:
        import pandas as pd
        e = pd.read_csv(el).set_index("time_s")
        ys = [float(c[len("eta_y"):-len("m_m")]) for c in e.columns]
        ds.coords["point_y_m"] = ("point", np.array(ys), {"units": "m", "long_name": "position along the waves"})
        ds["eta_at_points_m"] = (("time_s", "point"), e.to_numpy(float),
                                 {"units": "m", "long_name": "surface elevation at the named points"})
    import time
    own = (run.get("versions") or {}).get("tlp-cosim", "unknown")
    ds.attrs.update({"Conventions": "CF-1.8",
                     "title": f"tlp-cosim run {sc.get('scenario', {}).get('name', folder.name)}",
                     "source": "tlp-cosim (co-simulation of a tension leg platform from FMI 2.0 components)",
                     "history": f"{time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())} tlp-cosim {own}: written from "
                                f"{folder.name}/timeseries.csv and run.json",
                     "status": run.get("status", "unknown"), "message": run.get("message", ""),
                     "end_time_s": float(run.get("end_time_s", np.nan)),
                     "scenario_sha256": run.get("scenario_sha256", ""),
                     "coordinates_convention": "x up from the sea floor, y along the waves; hinge_z_mwl_m gives "
                                               "the height in z up from the mean water level",
                     "scenario_toml": toml_io.dumps(sc) if sc else ""})
    ds.attrs.update(_flat("scenario", sc))
    # the sea as applied (the resolved Tp and gamma, a table's own Hs): what a reader of the file needs
    for k, v in (run.get("applied_sea") or {}).items():
        if v is not None:
            ds.attrs[f"applied_sea_{k}"] = v
    return ds


def _add_loads(ds, ts, sc: dict, shape) -> None:
    """The anchor tension, the effective tension and bending moment at every node over time with their
    envelopes (with tendon snapshots), and Miner's fatigue damage (orchestrator.analysis.tendon_loads,
    orchestrator.analysis.fatigue)."""
    from orchestrator.analysis.tendon_loads import bending_moment, effective_tension, envelopes, fibre_damage
    from orchestrator.app.limits import fatigue_life, fatigue_start
    from orchestrator.app.scenario import scenario_from_data
    scenario = scenario_from_data(sc, "run.json")
    props = scenario.beam_properties()
    beam = sc["tendon"]["model"] == "beam"
    q = props.net_buoyancy if beam else 0.0          # the massless spring carries one tension
    top = ts["top_tension_N"].to_numpy(float)
    tt = ts.index.to_numpy(float)
    ds["anchor_tension_N"] = ("time_s", top + q * props.length,
                              {"units": "N", "long_name": "effective tension at the anchor"})
    ds.attrs.update({"min_top_tension_N": float(top.min()), "max_anchor_tension_N": float((top + q * props.length).max()),
                     "tendon_steel_area_m2": float(props.steel_area)})
    # the one fatigue count of run.json (orchestrator/app/limits.py): past the sea's ramp
    axial = fatigue_life(scenario, tt, top)
    if axial is not None:
        ds.attrs.update({"fatigue_sn_curve": axial["sn_curve"], "fatigue_from_s": axial["from_s"],
                         "fatigue_axial_damage": axial["damage"],
                         "fatigue_axial_damage_per_year": axial["damage_per_year"],
                         "fatigue_axial_life_years": axial["life_years"],
                         "fatigue_axial_equivalent_range_MPa": axial["equivalent_range_MPa"]})
    if shape is None or not beam:
        return
    times, nodes, _, y = shape
    n = int(sc["build"]["tendon_nodes"])
    ds_len = props.length / n
    s = nodes * ds_len
    Te = effective_tension(np.interp(times, tt, top), s, props.length, q)
    M = bending_moment(y, ds_len, props.EI)
    ds.coords["tendon_arc_length_m"] = ("node", s, {"units": "m", "long_name": "arc length from the anchor"})
    ds["tendon_effective_tension_N"] = (("shape_time_s", "node"), Te, {"units": "N", "long_name": "effective tension"})
    ds["tendon_bending_moment_Nm"] = (("shape_time_s", "node"), M, {"units": "N m", "long_name": "bending moment EI v_ss"})
    for name, field, unit in (("tendon_effective_tension", Te, "N"), ("tendon_bending_moment", M, "N m")):
        for k, v in envelopes(field).items():
            ds[f"{name}_{k}_{unit.replace(' ', '')}"] = ("node", v, {"units": unit, "long_name": f"{k} over the snapshots"})
    # the same window as the axial count: the snapshots past the sea's ramp
    keep = times >= fatigue_start(scenario)
    span = float(times[keep][-1] - times[keep][0]) if keep.sum() > 1 else 0.0
    per_node = [fibre_damage(Te[keep, j], M[keep, j], props.steel_area, props.area_moment, props.outer_diameter / 2,
                             span) for j in range(Te.shape[1])]
    ds["tendon_fatigue_damage_per_year"] = ("node", np.array([d["damage_per_year"] for d in per_node]),
                                            {"units": "1", "long_name": "Miner's damage per year of the worst of "
                                             "the section's two extreme fibres in the plane of bending "
                                             "(DNV-RP-C203 D, seawater with cathodic protection), from the "
                                             "snapshots past the sea's ramp (the window of "
                                             "fatigue_axial_damage): resolve the wave periods with "
                                             "run.shape_interval"})
    ds["tendon_fatigue_worst_fibre"] = ("node", np.array([d["worst_side"] for d in per_node]),
                                        {"units": "1", "long_name": "the fibre whose damage is reported: +1 on "
                                         "the +y side (stretched by a positive bending moment), -1 on the -y side"})


def write_netcdf(folder: Path, path: Path | None = None) -> Path:
    """Write ``results.nc`` (or ``path``) from a result folder; returns its path."""
    folder = Path(folder)
    path = Path(path) if path is not None else folder / "results.nc"
    ds = build_dataset(folder)
    # CF: a coordinate has no fill value (xarray gives every float variable NaN as one by default)
    encoding = {c: {"_FillValue": None} for c in ds.coords}
    return atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine="scipy", format="NETCDF3_64BIT", encoding=encoding))
