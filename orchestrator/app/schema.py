"""The scenario's schema: every key of every section, with its type and its finite range, declared once.

The keys of ``[hull]``, ``[tendon]`` and ``[waves]`` are the models' own parameter declarations
(``fmus/common/parameters.py``: the FMUs check the same ranges), less the physical constants that all
of them read, which are ``[environment]``'s (``g``, ``water_density``); ``[scenario]``, ``[tendon]``'s
``model`` and ``probe_height``, ``[run]`` and ``[build]`` are declared here. From the declarations a
pydantic model is made per section (strict: a bool is not a number, the string "false" is not a
bool, a float is not an integer; NaN and infinity are refused; unknown keys are refused), so that a
scenario is typed and bounded before anything is loaded. :func:`check_types` turns pydantic's first
complaint into one line that names the key, its value and what is allowed.

pydantic, rather than more checks of our own: it types every key strictly in one pass, and
:func:`json_schema` gives editors (VS Code, taplo) the same schema to check TOML files as they are
typed (``tlp-cosim schema``).
"""
from __future__ import annotations

import math
from typing import Annotated, Literal, Union

from pydantic import ConfigDict, Field, ValidationError, create_model

from fmus.common.parameters import Parameter, declared
from fmus.hull.properties import HullProperties
from fmus.tendon.properties import MAX_INITIAL_TOP_OFFSET, SpringProperties, TendonProperties
from fmus.waves.current import CURRENT_PROFILES
from fmus.waves.sea_parameters import SEA_PARAMETERS

__all__ = ["SECTIONS", "ENVIRONMENT_KEYS", "defaults", "check_types", "json_schema", "SchemaError", "FORCING", "WAVE_EVALUATION",
           "TENDON_MODELS", "NAME_PATTERN"]

FORCING = ("none", "hull", "all")
WAVE_EVALUATION = ("local", "fmu")
"""Where the bodies' wave kinematics are computed: ``local`` (default), inside the hull and tendon
FMUs from the same sea parameters (no 240 values through FMI per step); ``fmu``, by the waves FMU,
connected to the bodies as in ``system.toml``. The same sea, bit for bit (tests/test_local_waves.py)."""
TENDON_MODELS = ("beam", "spring")
# a scenario's name names its result folders: letters, digits, '.', '_', '-', and short
NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$"


def _coupling_schemes() -> tuple:
    from orchestrator.engine.coupling import SCHEMES
    return SCHEMES


P = Parameter
SCENARIO_KEYS = (
    P("name", "custom", "", "Name of the scenario; names its result folders (letters, digits, . _ -; "
      "at most 64)", str),
    P("description", "", "", "What the scenario is for", str),
)
TENDON_EXTRA_KEYS = (
    P("model", "beam", "", "Tendon model: beam (finite differences) or spring (massless)", str,
      choices=TENDON_MODELS),
    P("probe_height", 282.0, "m", "Height above the sea floor of the tendon surge column", float, 0.0,
      "length"),
    P("yield_stress", 355e6, "Pa", "Yield stress of the tendon's steel (S355 by default): a beam tendon whose mean "
      "axial stress at rest exceeds it is warned about (computed before the run; among its warnings and in "
      "run.json)", float, 0.0, 5e9, lo_open=True),
)
RUN_KEYS = (
    P("duration", 600.0, "s", "Simulated time", float, 0.0, 1e6, lo_open=True),
    P("macro_step", 0.05, "s", "Macro (communication) step H", float, 0.0, 1.0, lo_open=True),
    P("output_interval", 0.1, "s", "Time between written rows: a multiple of macro_step", float, 0.0, 1e6,
      lo_open=True),
    P("forcing", "all", "", "none: free vibration; hull: waves on the hull only; all: hull and tendon", str,
      choices=FORCING),
    P("coupling", "auto", "", "Coupling scheme (docs/coupling.md)", str),
    P("coupling_iterations", 15, "", "Corrector iterations of the coupling scheme (at least 1: without a "
      "corrector the Newton is the explicit exchange, which is coupling = explicit-hull-motion)", int, 1, 50),
    P("allow_unstable_coupling", False, "", "Run an explicit coupling scheme whose loop gain exceeds one for the "
      "scenario (it blows up: for studies of the instability); refused before the run otherwise", bool),
    P("coupling_rel_tol", 1e-6, "", "Relative tolerance of the Newton coupling", float, 0.0, 1.0),
    P("coupling_joint_tol", 1e-9, "m/s", "Joint-velocity tolerance of IJCSA", float, 0.0, 1.0),
    P("coupling_beta", 0.5, "", "Relaxation of the coupling correction", float, 0.0, 2.0),
    P("initial_offset", 0.0, "m", "Initial surge of the tendon top (free vibration)", float, -MAX_INITIAL_TOP_OFFSET,
      MAX_INITIAL_TOP_OFFSET),
    P("displaced_kinematics", False, "", "Tendon wave kinematics at the displaced node positions", bool),
    P("shape_interval", 0.0, "s", "Time between written tendon shapes (0: none); a multiple of macro_step",
      float, 0.0, 1e6),
    P("wave_evaluation", "local", "", "local: each body evaluates the sea; fmu: the waves FMU does", str,
      choices=WAVE_EVALUATION),
    P("coupling_max_halvings", 4, "", "Halvings of a macro step that fails to converge", int, 0, 12),
)
BUILD_KEYS = (
    P("tendon_nodes", 50, "", "Tendon nodes that carry wave loads (fixed in the FMUs)", int, 2, 2000),
    P("hull_strips", 10, "", "Hull strips for Morison loads (fixed in the FMUs)", int, 1, 1000),
)
# where a scenario's default differs from the FMU's: a run starts from rest, so its sea ramps in
SCENARIO_SEA_DEFAULTS = {"ramp_time": 20.0}


def _merge(*groups) -> tuple[Parameter, ...]:
    seen, out = set(), []
    for g in groups:
        for p in g:
            if p.name not in seen:
                seen.add(p.name)
                out.append(p)
    return tuple(out)


ENVIRONMENT_KEYS = ("g", "water_density")
"""The physical constants every model reads: one home, ``[environment]``, set into each FMU from there (each
model's own copy of the key, once ``hull.g`` and ``waves.g``, could contradict the others)."""


def _own(params) -> tuple[Parameter, ...]:
    return tuple(p for p in params if p.name not in ENVIRONMENT_KEYS)


SECTIONS: dict[str, tuple[Parameter, ...]] = {
    "scenario": SCENARIO_KEYS,
    "environment": tuple(p for p in declared(HullProperties, fmi_only=True) if p.name in ENVIRONMENT_KEYS),
    "hull": _own(declared(HullProperties, fmi_only=True)),
    "tendon": _own(_merge(declared(TendonProperties, fmi_only=True), declared(SpringProperties), TENDON_EXTRA_KEYS)),
    "waves": _own(SEA_PARAMETERS),
    "run": RUN_KEYS,
    "build": BUILD_KEYS,
}
"""Every section's keys, in order."""

_MAX_TEXT = 10000


def defaults() -> dict:
    """{section: {key: default}} of every key."""
    d = {s: {p.name: p.default for p in ps} for s, ps in SECTIONS.items()}
    d["waves"].update(SCENARIO_SEA_DEFAULTS)
    return d


def _annotation(section: str, p: Parameter):
    if p.kind is bool:
        return bool
    if p.kind is str:
        if section == "run" and p.name == "coupling":
            return Literal[_coupling_schemes()]
        if p.choices:
            return Literal[p.choices]
        if section == "scenario" and p.name == "name":
            return Annotated[str, Field(pattern=NAME_PATTERN)]
        return Annotated[str, Field(max_length=_MAX_TEXT)]
    bounds = {}
    if isinstance(p.lo, (int, float)):
        bounds["gt" if p.lo_open else "ge"] = p.lo
    if isinstance(p.hi, (int, float)):
        bounds["lt" if p.hi_open else "le"] = p.hi
    if section == "waves" and p.name == "current_profile":
        # by name or by code
        return Union[Annotated[int, Field(**bounds)], Literal[CURRENT_PROFILES]]
    return Annotated[p.kind, Field(**bounds)]


_CONFIG = ConfigDict(strict=True, extra="forbid", allow_inf_nan=False)
_DEFAULTS = defaults()
_MODELS = {s: create_model(f"{s}_section", __config__=_CONFIG,
                           **{p.name: (_annotation(s, p), Field(default=_DEFAULTS[s][p.name],
                                                                description=p.description +
                                                                (f" [{p.unit}]" if p.unit else "")))
                              for p in ps})
           for s, ps in SECTIONS.items()}


class SchemaError(ValueError):
    """A key of the wrong type, out of its range, or unknown; the message is one line."""


_PROBLEM = {
    "float_type": "is not a number", "int_type": "is not an integer", "bool_type": "is not true or false",
    "string_type": "is not a string", "finite_number": "is not finite", "literal_error": "is not a known choice",
    "string_pattern_mismatch": "is not a valid name", "string_too_long": "is too long",
}


def _allowed(section: str, p: Parameter) -> str:
    if p.kind is bool:
        return "true or false"
    if section == "run" and p.name == "coupling":
        return "one of " + ", ".join(_coupling_schemes())
    if section == "scenario" and p.name == "name":
        return "1 to 64 letters, digits, '.', '_' or '-', starting with a letter or digit"
    if p.kind is str and not p.choices:
        return f"a string of at most {_MAX_TEXT} characters"
    if section == "waves" and p.name == "current_profile":
        return "one of " + ", ".join(CURRENT_PROFILES) + " or their codes 0-4"
    rng = p.describe()
    what = "an integer" if p.kind is int else "a real number" if p.kind is float else "a value"
    if p.kind in (int, float) and rng:
        return f"{what} in {rng}" + (f" {p.unit}" if p.unit else "")
    return rng or what


def key_text(key) -> str:
    """A key as written in a message: as it is if it is a plain name, else quoted (a newline, spaces,
    a very long key must not break the one line)."""
    k = str(key)
    if k.replace("_", "a").replace("-", "a").isalnum() and len(k) <= 64:
        return k
    return _short(k)


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:60] + "...' (" + str(len(str(value))) + " characters)"


def check_types(section: str, values: dict) -> dict:
    """``values`` of ``section`` typed and within their declared bounds (bounds that name another key,
    and relations between keys, are checked by the caller); else :class:`SchemaError`."""
    if section not in _MODELS:
        raise SchemaError(f"unknown section [{key_text(section)}]: allowed {', '.join(_MODELS)}")
    try:
        _MODELS[section].model_validate(values)
    except ValidationError as exc:
        err = exc.errors()[0]
        key = str(err["loc"][0]) if err["loc"] else "?"
        if err["type"] == "extra_forbidden":
            raise SchemaError(f"unknown key {section}.{key_text(key)}: allowed "
                              f"{', '.join(p.name for p in SECTIONS[section])}") from None
        p = next(q for q in SECTIONS[section] if q.name == key)
        value = values.get(key)
        unit = f" {p.unit}" if p.unit and isinstance(value, (int, float)) and not isinstance(value, bool) else ""
        problem = _PROBLEM.get(err["type"], "is out of range")
        if isinstance(value, float) and not math.isfinite(value):
            problem = "is not finite"
        if (section, key) == ("waves", "current_profile") and problem != "is out of range":
            problem = "is not a known profile"
        raise SchemaError(f"parameter {section}.{key} = {_short(value)}{unit} {problem}: "
                          f"allowed {_allowed(section, p)}") from None
    return values


def json_schema() -> dict:
    """A JSON Schema of a scenario file (its sections and keys), for editors that check TOML."""
    top = create_model("tlp_cosim_scenario", __config__=ConfigDict(extra="forbid"),
                       **{s: (m, Field(default_factory=m)) for s, m in _MODELS.items()})
    schema = top.model_json_schema()
    schema["title"] = "tlp-cosim scenario"
    return schema
