"""The system description (``system.toml``): which FMU variable feeds which, expanded and checked.

``system.toml`` is data: each connection has a source and a destination
pattern, an optional index range (the tendon's nodes, the hull's strips)
and an optional condition (which bodies the waves load, the explicit
exchange). :func:`expand_connections` turns it into ("fmu.variable",
"fmu.variable") pairs for one scenario; :func:`connect` checks each pair
against the FMUs' model descriptions (names, causalities, units) and groups
them into links the run loop transfers with one FMI call per side.
"""
from __future__ import annotations

try:                      # the engine imports nothing of the app (docs/architecture.md): its own backport import
    import tomllib
except ModuleNotFoundError:          # Python 3.10
    import tomli as tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from fmus.common.hinge import COMPLIANCE, HINGE_FORCE, HINGE_STATE
from orchestrator.engine.slave import Slave

__all__ = ["InterfaceError", "load_system_description", "expand_connections", "count_indexed", "SystemSizes",
           "check_interfaces", "connect", "HINGE_INTERFACE", "FMU_FILES", "fmu_paths"]

# what both bodies must offer at the hinge
HINGE_INTERFACE = HINGE_FORCE + HINGE_STATE + COMPLIANCE


# the FMU files of one system in one folder, as ``tlp-cosim build`` writes them
FMU_FILES = {"waves": "TlpWaves.fmu", "hull": "TlpHull.fmu", "beam": "TlpTendonBeam.fmu",
             "spring": "TlpTendonSpring.fmu"}


class InterfaceError(ValueError):
    """FMUs that do not fit together (sizes, names, units, causalities)."""


def load_system_description() -> dict:
    return tomllib.loads(resources.files("orchestrator.engine").joinpath("system.toml").read_text())


def expand_connections(sc, n_nodes: int, n_strips: int, jacobi: str | None = None) -> list[tuple[str, str]]:
    """The connections of ``system.toml`` for scenario ``sc``, expanded over their index ranges, as
    ("fmu.variable", "fmu.variable") pairs; with ``jacobi`` (a pairing: "hull-motion" or
    "tendon-motion") also the hinge pair of the explicit fixed-step exchange of generic FMI masters."""
    run = sc["run"]
    if jacobi not in (None, "hull-motion", "tendon-motion"):
        raise ValueError(f"jacobi = {jacobi!r}: choose None, 'hull-motion' or 'tendon-motion'")
    flags = {"forcing_all": run["forcing"] == "all", "forcing_hull": run["forcing"] in ("hull", "all"),
             "displaced_kinematics": bool(run["displaced_kinematics"]),
             "jacobi_hull_motion": jacobi == "hull-motion", "jacobi_tendon_motion": jacobi == "tendon-motion"}
    ranges = {"tendon_nodes": n_nodes, "hull_strips": n_strips}
    out = []
    for c in load_system_description()["connection"]:
        if "when" in c and not flags[c["when"]]:
            continue
        idx = range(1, ranges[c["range"]] + 1) if "range" in c else [None]
        for i in idx:
            for f in c.get("fields", [None]):
                kw = {"f": f, "i": i, "j": (i + n_nodes) if i is not None else None}
                out.append((c["from"].format(**kw), c["to"].format(**kw)))
    return out


def count_indexed(slave: Slave, prefix: str, field_: str) -> int:
    """How many ``prefix[i].field_`` variables ``slave`` has (i = 1, 2, ...)."""
    n = 0
    while slave.has(f"{prefix}[{n + 1}].{field_}"):
        n += 1
    return n


@dataclass(frozen=True)
class SystemSizes:
    nodes: int     # tendon nodes with wave kinematics (anchor excluded)
    strips: int    # hull strips


def check_interfaces(slaves: dict, paths: dict) -> SystemSizes:
    """The sizes of the system, after checking that the waves, hull and tendon FMUs fit together."""
    NT = count_indexed(slaves["tendon"], "node", "u")
    NH = count_indexed(slaves["hull"], "strip", "u")
    NS = count_indexed(slaves["waves"], "station", "x")
    if NT == 0 or NH == 0 or NS == 0:
        raise InterfaceError(f"FMUs do not fit: tendon has {NT} nodes, hull {NH} strips, waves {NS} stations "
                             f"(is each FMU the right kind? {paths})")
    if NS != NT + NH:
        raise InterfaceError(f"FMUs do not fit: the waves FMU has {NS} stations but the tendon's {NT} nodes "
                             f"and the hull's {NH} strips need {NT + NH}; rebuild them together with "
                             f"'tlp-cosim build --tendon-nodes {NT} --hull-strips {NH}'")
    for name in ("tendon", "hull"):
        s = slaves[name]
        for v in HINGE_INTERFACE:
            if not s.has(v):
                raise InterfaceError(f"FMUs do not fit: the {name} FMU ({s.path.name}) has no variable {v!r}")
    return SystemSizes(NT, NH)


def connect(slaves: dict, pairs, skip=lambda fmu: False) -> dict:
    """Check each ("fmu.var", "fmu.var") pair and group them per (source, destination) FMU:
    {(src, dst): (src slave, src value references, dst slave, dst value references)}. Pairs between
    the waves FMU and a body for which ``skip(body)`` holds are left out."""
    groups: dict[tuple, tuple[list, list]] = {}
    for src, dst in pairs:
        sf, sv = src.split(".", 1)
        df, dv = dst.split(".", 1)
        if "waves" in (sf, df) and skip(df if sf == "waves" else sf):
            continue
        ss, ds = slaves[sf], slaves[df]
        for s, v, want in ((ss, sv, "output"), (ds, dv, "input")):
            if not s.has(v):
                raise InterfaceError(f"FMUs do not fit: {s.name} FMU ({s.path.name}) has no variable {v!r}")
            if s.variables[v].causality != want:
                raise InterfaceError(f"FMUs do not fit: {s.name}.{v} is {s.variables[v].causality}, "
                                     f"a connection needs an {want}")
        us, ud = ss.variables[sv].unit, ds.variables[dv].unit
        if us != ud:
            raise InterfaceError(f"FMUs do not fit: {src} is in {us!r} but {dst} in {ud!r}")
        g = groups.setdefault((sf, df), ([], []))
        g[0].append(ss.variables[sv].valueReference)
        g[1].append(ds.variables[dv].valueReference)
    return {k: (slaves[k[0]], v[0], slaves[k[1]], v[1]) for k, v in groups.items()}


def fmu_paths(fmu_dir: Path, tendon_model: str) -> dict:
    d = Path(fmu_dir)
    paths = {"waves": d / FMU_FILES["waves"], "hull": d / FMU_FILES["hull"], "tendon": d / FMU_FILES[tendon_model]}
    for k, p in paths.items():
        if not p.is_file():
            raise FileNotFoundError(f"{k} FMU not found: {p} (build it with 'tlp-cosim build --out {d}')")
    return paths
