"""Export a scenario as an SSP 1.0 file (System Structure and Parameterization), for other FMI tools.

The ``.ssp`` is a zip with ``SystemStructure.ssd`` (the three FMUs, their
connectors and connections, one parameter set per component inline) and
``resources/``: the FMUs and ``tlp.ssv``, the same values as one system-level
parameter set with ``component.variable`` names (the form
``fmpy.ssp.simulation.simulate_ssp(parameter_set=...)`` takes).

A generic FMI master exchanges every connection once per step, all FMUs
stepping from the values at t_n (Jacobi): the hinge pair is then a plain
connection, in the pairing whose explicit loop gain is the smaller for the
scenario (``orchestrator/engine/initialise.py``, ``explicit_loop_gains``):
``hull-motion`` (tendon top state to hull, ``hinge_x`` -> ``hinge_x_end``
..., hull reaction to tendon) for a light hull, ``tendon-motion`` (the
tendon's top follows the hull's surge, the hull takes the tendon's lateral
force and its height, every FMU extrapolating its inputs across the step)
for a heavy one. Our master runs the same exchange with
``--coupling explicit-jacobi``; the pairing and both gains are written into
the system's description and reported through ``log``. The values are those our master's own
initialisation applies (the hull's static equilibrium, the tendon's static
shape under its tension, the wave stations at the bodies), and every
connected input starts at the value of its source after initialisation,
so the first step is consistent whichever way an importer initialises.
``hold_inputs_until = H/2`` makes the first step use the values of the
initialisation, in our master as in an importer that zeroes inputs before
the first step (fmpy's SSP runner does) or one that transfers outputs first
(libcosim does).
"""
from __future__ import annotations

import shutil
import tempfile
import zipfile
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement, indent, register_namespace, tostring

from fmus.common.units import BASE_UNITS
from orchestrator.engine.coupling import JACOBI, JACOBI_PAIRINGS

__all__ = ["export_ssp", "export_osp", "NS", "OSP_NS", "parameter_values"]

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
# the conventional prefixes: libcosim's parser matches "ssd:..." tags literally
for _p, _u in NS.items():
    register_namespace(_p, _u)
_FMU_TYPE = "application/x-fmu-sharedlibrary"
_SSV_TYPE = {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean", "String": "String", "Enumeration": "Integer"}


MONITORED = [("hull", "hinge_y"), ("hull", "hinge_x"), ("hull", "pitch"), ("hull", "reaction_fx"),
             ("hull", "reaction_fy"), ("tendon", "probe_y"), ("tendon", "setdown"), ("waves", "eta")]


def _q(prefix, tag):
    return f"{{{NS[prefix]}}}{tag}"


def parameter_values(sc, fmu_dir, step: float, pairing: str | None = None) -> tuple[dict, list, dict]:
    """Initialise the system once, as our master does for the explicit exchange, and return (values
    per component {name: {variable: value}}, the expanded connections, {"variables": the slaves'
    variable tables, "paths": their FMU files, "scheme": the pairing's scheme name, "gains": the
    loop gain of each pairing}). ``pairing``: "hull-motion" or "tendon-motion" instead of the one of
    smaller loop gain."""
    if pairing is not None and pairing not in JACOBI_PAIRINGS:
        raise ValueError(f"pairing {pairing!r}: choose one of {', '.join(JACOBI_PAIRINGS)}")
    from orchestrator.engine.cosimulation import FmuSystem
    from orchestrator.engine.system import fmu_paths
    coupling = JACOBI if pairing is None else JACOBI_PAIRINGS[pairing].name
    # the importer's step is the run's (and the rows our master would write, a multiple of it, are not
    # the export's concern)
    # an export of an unstable pairing is the user's to run (the note gives its gain), not ours to refuse
    sc = sc.with_overrides({"run": {"coupling": coupling, "macro_step": step, "output_interval": step,
                                    "allow_unstable_coupling": True}})
    fmus = FmuSystem(sc, fmu_paths(fmu_dir, sc["tendon"]["model"]), hold=step / 2)
    try:
        values = {k: dict(getattr(s, "applied", {})) for k, s in fmus.slaves.items()}
        conns = fmus.pairs
        # a connected input our initialisation did not set starts at its source's value
        for src, dst in conns:
            sf, sv = src.split(".", 1)
            df, dv = dst.split(".", 1)
            values[df].setdefault(dv, float(fmus.slaves[sf].get([sv])[sv]))
        tables = {k: s.variables for k, s in fmus.slaves.items()}
        paths = {k: s.path for k, s in fmus.slaves.items()}
        scheme, gains = fmus.scheme, dict(fmus.jacobi_gains)
    finally:
        fmus.close()
    return values, conns, {"variables": tables, "paths": paths, "scheme": scheme, "gains": gains}


def pairing_note(info: dict) -> str:
    """One line on the pairing chosen and both loop gains, from :func:`parameter_values`' info."""
    g = info["gains"]
    chosen = info["scheme"].removeprefix("explicit-jacobi-")
    forced = "" if g[chosen] <= min(g.values()) else ", not the smaller: as asked"
    return (f"pairing {chosen}{forced} (explicit loop gain {g[chosen]:.3g}; the other pairing's "
            + ", ".join(f"{k} {v:.3g}" for k, v in g.items() if k != chosen) + "; stable below 1)")


def _ssv_value(parent, typ, value):
    t = _SSV_TYPE[typ]
    el = SubElement(parent, _q("ssv", t))
    if t == "Boolean":
        el.set("value", "true" if bool(value) else "false")
    elif t == "Integer":
        el.set("value", str(int(value)))
    elif t == "Real":
        el.set("value", repr(float(value)))
    else:
        el.set("value", str(value))


def _parameter_set(values: dict, table: dict, name: str, prefix: str = "") -> Element:
    ps = Element(_q("ssv", "ParameterSet"), {"version": "1.0", "name": name})
    params = SubElement(ps, _q("ssv", "Parameters"))
    for var, val in sorted(values.items()):
        p = SubElement(params, _q("ssv", "Parameter"), {"name": prefix + var})
        _ssv_value(p, table[var].type, val)
    return ps


def export_ssp(sc, out: Path, fmu_dir, step: float = 0.005, stop_time: float | None = None,
               ssv_strings: bool = False, log=None, pairing: str | None = None) -> Path:
    """Write ``sc`` as an SSP file at ``out`` (FMUs from ``fmu_dir``), for a fixed step ``step`` [s].
    ``tlp.ssv`` leaves out String variables unless ``ssv_strings`` (fmpy 0.3.32 cannot set them; without
    them they are checked to equal the FMUs' defaults, so nothing is lost). ``log``: called with
    one line on the pairing chosen (:func:`pairing_note`). ``pairing``: the one to write instead of
    the one of smaller loop gain."""
    out = Path(out)
    values, conns, info = parameter_values(sc, fmu_dir, step, pairing)
    if log is not None:
        log(pairing_note(info))
    tables, paths = info["variables"], info["paths"]
    for comp, vals in values.items():
        for var, val in vals.items():
            v = tables[comp][var]
            if v.type == "String" and not ssv_strings and str(val) != str(v.start):
                raise ValueError(f"{comp}.{var} = {val!r} differs from the FMU's default {v.start!r}, and "
                                 "fmpy's SSP runner cannot set String variables: export it with export-osp "
                                 "for libcosim, which sets them, or leave that free-text key empty")
            if v.type == "Boolean" and not bool(val) and str(v.start).lower() not in ("false", "0"):
                raise ValueError(f"{comp}.{var} = false differs from the FMU's default {v.start!r}, and "
                                 "fmpy's SSP runner sets every Boolean of a parameter set to true: change "
                                 "the FMU's default")
    root = Element(_q("ssd", "SystemStructureDescription"), {"version": "1.0", "name": f"tlp_{sc.name}",
                                                             "generationTool": "tlp-cosim export-ssp"})
    system = SubElement(root, _q("ssd", "System"), {"name": "tlp", "description": (
        f"{sc['scenario']['description'] or sc.name}; explicit exchange at {step:g} s, {pairing_note(info)}")})
    elements = SubElement(system, _q("ssd", "Elements"))
    used: dict[str, dict[str, str]] = {c: {} for c in values}
    for src, dst in conns:
        sf, sv = src.split(".", 1)
        df, dv = dst.split(".", 1)
        used[sf][sv] = "output"
        used[df][dv] = "input"
    # outputs worth watching, declared as connectors so that importers record them (fmpy's SSP runner
    # returns connectors only)
    for comp, var in MONITORED:
        used[comp].setdefault(var, "output")
    units = set()
    for comp in ("waves", "hull", "tendon"):
        c = SubElement(elements, _q("ssd", "Component"), {"name": comp, "type": _FMU_TYPE,
                                                          "source": f"resources/{paths[comp].name}"})
        cons = SubElement(c, _q("ssd", "Connectors"))
        for var, kind in used[comp].items():
            con = SubElement(cons, _q("ssd", "Connector"), {"name": var, "kind": kind})
            unit = tables[comp][var].unit
            r = SubElement(con, _q("ssc", "Real"))
            if unit:
                r.set("unit", unit)
                units.add(unit)
        pb = SubElement(SubElement(c, _q("ssd", "ParameterBindings")), _q("ssd", "ParameterBinding"))
        pv = SubElement(pb, _q("ssd", "ParameterValues"))
        pv.append(_parameter_set(values[comp], tables[comp], comp))
    cx = SubElement(system, _q("ssd", "Connections"))
    for src, dst in conns:
        sf, sv = src.split(".", 1)
        df, dv = dst.split(".", 1)
        SubElement(cx, _q("ssd", "Connection"), {"startElement": sf, "startConnector": sv,
                                                 "endElement": df, "endConnector": dv})
    if units:
        ud = SubElement(root, _q("ssd", "Units"))
        for u in sorted(units):
            el = SubElement(ud, _q("ssc", "Unit"), {"name": u})
            SubElement(el, _q("ssc", "BaseUnit"), {k: str(v) for k, v in BASE_UNITS.get(u, {}).items()})
    SubElement(root, _q("ssd", "DefaultExperiment"),
               {"startTime": "0.0", "stopTime": repr(float(stop_time or sc["run"]["duration"]))})
    indent(root)
    ssd = b'<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root, encoding="utf-8")
    # one system-level parameter set with component.variable names (fmpy's parameter_set)
    flat_root = Element(_q("ssv", "ParameterSet"), {"version": "1.0", "name": "tlp"})
    params = SubElement(flat_root, _q("ssv", "Parameters"))
    for comp in ("waves", "hull", "tendon"):
        for var, val in sorted(values[comp].items()):
            typ = tables[comp][var].type
            if typ == "String" and not ssv_strings:
                continue
            if typ == "Boolean" and not bool(val):
                # fmpy's SSP runner sets every Boolean of its parameter set to true (it tests the
                # literal "false" against 0.0): a false one is left to the FMU's default, checked above
                # to be false
                continue
            p = SubElement(params, _q("ssv", "Parameter"), {"name": f"{comp}.{var}"})
            _ssv_value(p, typ, val)
    indent(flat_root)
    ssv = b'<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(flat_root, encoding="utf-8")
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp) / out.name
        with zipfile.ZipFile(t, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("SystemStructure.ssd", ssd)
            z.writestr("resources/tlp.ssv", ssv)
            for comp in ("waves", "hull", "tendon"):
                z.write(paths[comp], f"resources/{paths[comp].name}")
        shutil.move(str(t), out)
    return out


OSP_NS = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"


def export_osp(sc, out_dir: Path, fmu_dir, step: float = 0.005, stop_time: float | None = None, log=None,
               pairing: str | None = None) -> Path:
    """Write ``sc`` as an Open Simulation Platform system structure: ``out_dir/OspSystemStructure.xml``
    beside copies of the three FMUs, the form libcosim's own configuration loader
    (``CosimExecution.from_osp_config_file``) and the ``cosim`` command line take. The same system as
    :func:`export_ssp`: the same initial values (String ones too: libcosim sets them), the same
    connections, a fixed step ``step`` [s] (libcosim's ``fixedStep`` algorithm: the explicit exchange).
    ``log``: called with one line on the pairing chosen; ``pairing``: as for :func:`export_ssp`."""
    out_dir = Path(out_dir)
    values, conns, info = parameter_values(sc, fmu_dir, step, pairing)
    if log is not None:
        log(pairing_note(info))
    tables, paths = info["variables"], info["paths"]
    root = Element(f"{{{OSP_NS}}}OspSystemStructure", {"version": "0.1"})
    SubElement(root, f"{{{OSP_NS}}}StartTime").text = "0.0"
    SubElement(root, f"{{{OSP_NS}}}EndTime").text = repr(float(stop_time or sc["run"]["duration"]))
    SubElement(root, f"{{{OSP_NS}}}BaseStepSize").text = repr(float(step))
    SubElement(root, f"{{{OSP_NS}}}Algorithm").text = "fixedStep"
    sims = SubElement(root, f"{{{OSP_NS}}}Simulators")
    for comp in ("waves", "hull", "tendon"):
        s = SubElement(sims, f"{{{OSP_NS}}}Simulator", {"name": comp, "source": paths[comp].name,
                                                          "stepSize": repr(float(step))})
        iv = SubElement(s, f"{{{OSP_NS}}}InitialValues")
        for var, val in sorted(values[comp].items()):
            typ = _SSV_TYPE[tables[comp][var].type]
            el = SubElement(SubElement(iv, f"{{{OSP_NS}}}InitialValue", {"variable": var}), f"{{{OSP_NS}}}{typ}")
            el.set("value", "true" if typ == "Boolean" and val else "false" if typ == "Boolean" else
                   str(int(val)) if typ == "Integer" else repr(float(val)) if typ == "Real" else str(val))
    cx = SubElement(root, f"{{{OSP_NS}}}Connections")
    for src, dst in conns:
        sf, sv = src.split(".", 1)
        df, dv = dst.split(".", 1)
        vc = SubElement(cx, f"{{{OSP_NS}}}VariableConnection")
        SubElement(vc, f"{{{OSP_NS}}}Variable", {"simulator": sf, "name": sv})
        SubElement(vc, f"{{{OSP_NS}}}Variable", {"simulator": df, "name": dv})
    register_namespace("", OSP_NS)
    indent(root)
    out_dir.mkdir(parents=True, exist_ok=True)
    for comp in ("waves", "hull", "tendon"):
        shutil.copy(paths[comp], out_dir / paths[comp].name)
    path = out_dir / "OspSystemStructure.xml"
    path.write_bytes(b'<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root, encoding="utf-8"))
    return path
