"""Scenarios: what to run, as data. A preset (``orchestrator/app/presets/*.toml``) or a user's TOML file.

A scenario has the sections ``[scenario]`` (name, description), ``[hull]``,
``[tendon]``, ``[waves]`` (parameters of the FMUs, by their FMI names),
``[run]`` (the master's settings) and ``[build]`` (sizes fixed in the FMUs).
Anything not given takes the default below (the paper's values where the
paper gives one). Unknown keys are refused with their name.
"""
from __future__ import annotations

import copy
import functools
import hashlib
import json
import math
from orchestrator.app import toml_io
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from fmus.common.checks import ModelAssumptionError, ParameterError, check_range
from fmus.common.parameters import declared, fmi_values
from fmus.hull.properties import RETIRED_KEYS as RETIRED_HULL_KEYS, HullProperties
from fmus.tendon.properties import SpringProperties, TendonProperties
from fmus.hull.equilibrium import stable_equilibrium
from fmus.hull.hydrostatics import check_submergence, hydrostatics
from fmus.waves.current import profile_code
from fmus.waves.sea_parameters import make_wave_field, sea_fmi_values
from orchestrator.app import schema
from orchestrator.app.schema import ENVIRONMENT_KEYS
from orchestrator.app.schema import FORCING, TENDON_MODELS, WAVE_EVALUATION  # noqa: F401 - re-exported

__all__ = ["Scenario", "load_scenario", "scenario_from_data", "preset_names", "step_warnings", "ScenarioError",
           "DEFAULTS", "FORCING", "TENDON_MODELS", "WAVE_EVALUATION"]


class ScenarioError(ValueError):
    """A scenario that cannot be run: unknown preset, malformed TOML, a bad key or value."""


# Every key of [hull], [tendon] and [waves] is a parameter its model declares (fmus/common/parameters.py):
# the FMU parameter of the same name, with its default, unit and range.
_HULL_KEYS = tuple(p.name for p in declared(HullProperties, fmi_only=True))
_BEAM_KEYS = tuple(p.name for p in declared(TendonProperties, fmi_only=True))
_SPRING_KEYS = tuple(p.name for p in declared(SpringProperties))

DEFAULTS = schema.defaults()
"""{section: {key: default}}: the schema's (``orchestrator/app/schema.py``)."""

# What a run may cost, checked before it starts (each follows from the inputs: a typo of a few
# characters must not hang the machine or exhaust its memory).
MAX_STEPS = 10**8
"""Macro steps and internal substeps of one run (about a day of wall time for the beam)."""
MAX_ROWS = 10**7
"""Rows of one time series (about 4 GB of CSV)."""
STEPS_PER_WAVE_PERIOD = 20
"""Macro steps per shortest wave period below which a run is warned about: the coupling's error is
about 1 % at the default step (20 per period of omega_max = 2 pi rad/s, docs/benchmarks.md) and grows
with the square of the step."""


def preset_names() -> list[str]:
    return sorted(p.name[:-5] for p in resources.files("orchestrator.app.presets").iterdir() if p.name.endswith(".toml"))


def _read(source: str) -> tuple[dict, str]:
    path = Path(source)
    if source in preset_names():
        text = resources.files("orchestrator.app.presets").joinpath(f"{source}.toml").read_text()
        origin = f"preset {source}"
    elif path.suffix == ".toml" or _exists(path):
        if not _exists(path) or not path.is_file():
            raise ScenarioError(f"scenario file not found: {_short(source)}")
        origin = str(path)
        try:
            text = path.read_bytes().decode("utf-8")
        except UnicodeDecodeError as exc:
            raise ScenarioError(f"{origin}: not UTF-8 text (byte {exc.start}): TOML files are UTF-8") from None
        except OSError as exc:
            raise ScenarioError(f"{origin}: cannot be read: {exc.strerror}") from None
    else:
        raise ScenarioError(f"unknown scenario {_short(source)}: give a preset ({', '.join(preset_names())}) "
                            "or a .toml file")
    try:
        return toml_io.loads(text), origin
    except toml_io.TOMLDecodeError as exc:
        raise ScenarioError(f"{origin}: malformed TOML: {exc}") from None


def _exists(path: Path) -> bool:
    try:
        return path.exists()
    except OSError:         # a name too long for the file system, a folder we may not enter
        return False


def _short(text: str) -> str:
    return repr(text) if len(text) <= 80 else repr(text[:60]) + f"... ({len(text)} characters)"


@dataclass
class Scenario:
    """A resolved scenario: every section complete, every value checked."""

    data: dict
    origin: str

    def __getitem__(self, section) -> dict:
        return self.data[section]

    @property
    def name(self) -> str:
        return self.data["scenario"]["name"]

    def with_overrides(self, overrides: dict) -> "Scenario":
        d = copy.deepcopy(self.data)
        for section, values in overrides.items():
            for k, v in values.items():
                if v is not None:
                    _check_key(d, section, k, self.origin)
                    d[section][k] = v
        return _validate(d, self.origin)

    def identity(self) -> str:
        """SHA-256 of every resolved setting (all but the description; the name is kept, since it names
        the result folders): two runs of one identity give the same rows."""
        d = copy.deepcopy(self.data)
        d["scenario"].pop("description", None)
        return hashlib.sha256(json.dumps(d, sort_keys=True, default=float).encode()).hexdigest()

    def _with_environment(self, section: str, keys) -> dict:
        """``keys`` of ``[section]``, the physical constants among them from ``[environment]``."""
        d, env = self.data[section], self.data["environment"]
        return {k: env[k] if k in ENVIRONMENT_KEYS else d[k] for k in keys}

    def hull_parameters(self) -> dict:
        """The hull FMU's parameters: the scenario's [hull] and [environment], each choice (the added-mass
        reading, the strip rule) as its Integer code."""
        return fmi_values(declared(HullProperties), self._with_environment("hull", _HULL_KEYS))

    def tendon_parameters(self) -> dict:
        t = self.data["tendon"]
        keys = _SPRING_KEYS if t["model"] == "spring" else _BEAM_KEYS
        return {**self._with_environment("tendon", keys), "probe_height": t["probe_height"]}

    def hull_properties(self) -> HullProperties:
        """The hull of this scenario, with ``build.hull_strips`` strips."""
        return HullProperties.from_mapping({**self.hull_parameters(), "n_strips": self.data["build"]["hull_strips"]})

    def beam_properties(self) -> TendonProperties:
        """The beam tendon of this scenario, with ``build.tendon_nodes`` segments."""
        return TendonProperties.from_mapping({**self._with_environment("tendon", _BEAM_KEYS),
                                              "n_segments": self.data["build"]["tendon_nodes"]})

    def sea(self) -> dict:
        """The scenario's sea as the waves model reads it: ``[waves]`` and ``[environment]``'s ``g``."""
        return {**self.data["waves"], "g": self.data["environment"]["g"]}

    def waves_parameters(self) -> dict:
        """The waves FMU's parameters: :meth:`sea`, calm (Hs 0) in free vibration."""
        w = self.sea()
        if self.data["run"]["forcing"] == "none":
            w["Hs"] = 0.0
        return w

    def waves_fmu_parameters(self, prefix: str = "") -> dict:
        """:meth:`waves_parameters` as the FMUs take them: each choice (spectrum, stretching, frequency
        rule) as its Integer code, each name ``prefix + name`` (``waves_`` for a body's own sea)."""
        return sea_fmi_values({prefix + k: v for k, v in self.waves_parameters().items()}, prefix)


def _validate(d: dict, origin: str) -> Scenario:
    """Every key typed and bounded (the schema), then what relates keys, what a run would cost and
    whether the model has a taut static equilibrium: all before any FMU is loaded."""
    try:
        for section, values in d.items():
            schema.check_types(section, values)
        w, r, t, h, env = d["waves"], d["run"], d["tendon"], d["hull"], d["environment"]
        w["current_profile"] = _in("waves", profile_code, w["current_profile"])
        h, t, w = {**h, **env}, {**t, **env}, {**w, "g": env["g"]}      # as the FMUs get them
        hull = _in("hull", HullProperties.from_mapping, {k: h[k] for k in _HULL_KEYS})
        _in("tendon", TendonProperties.from_mapping, {k: t[k] for k in _BEAM_KEYS})
        _in("tendon", lambda: SpringProperties(**{k: t[k] for k in _SPRING_KEYS}))
        check_range("tendon.probe_height", t["probe_height"], 0.0, t["length"], unit="m")
        _check_tendon_keys_used(d["tendon"])
        # the sea as the FMUs will make it (a spectrum, its peak below omega_max, a current profile)
        _in("waves", make_wave_field, w)
        _check_steps(r, t, h, d["build"]["tendon_nodes"])
        if abs(w["depth"] - h["water_depth"]) > 1e-9:
            raise ParameterError("waves.depth", w["depth"], f"equal to hull.water_depth = {h['water_depth']}",
                                 "m", problem="disagrees with the hull")
        if t["length"] >= h["water_depth"]:
            raise ParameterError("tendon.length", t["length"],
                                 f"< hull.water_depth = {h['water_depth']} m (the hinge is under water)", "m")
        if d["hull"]["inner_diameter"] != DEFAULTS["hull"]["inner_diameter"]:
            # the paper's datum, kept in the FMU's description; the hull is a rigid body of given mass,
            # inertia and outer shape, so a change here would be accepted and ignored
            raise ParameterError("hull.inner_diameter", d["hull"]["inner_diameter"], f"its default "
                                 f"{DEFAULTS['hull']['inner_diameter']:g} m: the dynamics do not use it (the hull's "
                                 "mass, inertia_cm and outer_diameter set them)", "m", problem="is not used")
        if r["displaced_kinematics"] and (t["model"] != "beam" or r["forcing"] != "all"):
            raise ParameterError("run.displaced_kinematics", True, "false unless the beam tendon takes the waves "
                                 f"(tendon.model = 'beam', run.forcing = 'all'; here {t['model']!r}, {r['forcing']!r})",
                                 problem="is not used")
        if abs(r["initial_offset"]) > 0.2 * t["length"]:
            raise ParameterError("run.initial_offset", r["initial_offset"],
                                 f"|offset| <= 0.2 tendon.length = {0.2 * t['length']:g} m (a small-angle start)",
                                 "m")
        _check_static_equilibrium(hull, t["length"])
    except (ParameterError, schema.SchemaError) as exc:
        raise ScenarioError(f"{origin}: {exc}") from None
    except (ValueError, ModelAssumptionError) as exc:  # the physics' own refusals (no equilibrium, a spectrum without a peak)
        raise ScenarioError(f"{origin}: {' '.join(str(exc).split())}") from None
    return Scenario(d, origin)


TENDON_MODEL_KEYS = {"beam": frozenset(_BEAM_KEYS) - set(ENVIRONMENT_KEYS), "spring": frozenset(_SPRING_KEYS)}
"""The [tendon] keys each tendon model reads (its parameter declarations): a key the chosen model does not
read must keep its default, else the scenario is refused (no key accepted and ignored)."""


def unused_tendon_keys(model: str) -> frozenset:
    """The [tendon] keys that ``model`` does not read and another model does."""
    others = frozenset().union(*(k for m, k in TENDON_MODEL_KEYS.items() if m != model))
    return others - TENDON_MODEL_KEYS[model]


def _check_tendon_keys_used(t: dict) -> None:
    model = t["model"]
    for k in sorted(unused_tendon_keys(model)):
        if t[k] != DEFAULTS["tendon"][k]:
            users = ", ".join(m for m, keys in TENDON_MODEL_KEYS.items() if k in keys)
            raise ParameterError(f"tendon.{k}", t[k], f"its default {DEFAULTS['tendon'][k]!r} with tendon.model = "
                                 f"{model!r}, which does not use it (the {users} tendon does)", problem="is not used")


def _in(section: str, fn, *args):
    """``fn(*args)``, its parameter errors naming their key with ``section``."""
    try:
        return fn(*args)
    except ParameterError as exc:
        raise exc.in_section(section) from None


def _multiple(name: str, value: float, step: float) -> None:
    k = value / step
    if abs(k - round(k)) > 1e-9 * max(1.0, k):
        raise ParameterError(name, value, f"a multiple of run.macro_step = {step:g} s (for example "
                             f"{max(1, round(k)) * step:g} s)", "s", problem="cannot be honoured")


def _check_steps(r: dict, t: dict, h: dict, nodes: int) -> None:
    """Step settings that can be honoured exactly, at a cost that can be paid (``nodes``: the tendon's,
    one row each per snapshot)."""
    dt, T = r["macro_step"], r["duration"]
    if dt > T:
        raise ParameterError("run.macro_step", dt, f"<= run.duration = {T:g} s", "s", problem="is longer than the run")
    _multiple("run.duration", T, dt)
    if r["output_interval"] < dt:
        raise ParameterError("run.output_interval", r["output_interval"], f">= run.macro_step = {dt:g} s", "s")
    _multiple("run.output_interval", r["output_interval"], dt)
    if r["shape_interval"] != 0.0:
        if r["shape_interval"] < dt:
            raise ParameterError("run.shape_interval", r["shape_interval"], f"0 or >= run.macro_step = {dt:g} s", "s")
        _multiple("run.shape_interval", r["shape_interval"], dt)
    if T / r["output_interval"] > MAX_ROWS:
        raise ParameterError("run.output_interval", r["output_interval"], f">= run.duration / {MAX_ROWS:.0e} = "
                             f"{T / MAX_ROWS:g} s (at most {MAX_ROWS:.0e} rows)", "s", problem="costs too much")
    if r["shape_interval"] != 0.0 and T / r["shape_interval"] * nodes > MAX_ROWS:
        raise ParameterError("run.shape_interval", r["shape_interval"], f">= run.duration * build.tendon_nodes / "
                             f"{MAX_ROWS:.0e} = {T * nodes / MAX_ROWS:g} s (at most {MAX_ROWS:.0e} rows of "
                             "tendon_shape.csv, one per node and snapshot)", "s", problem="costs too much")
    for key, sub in (("hull.max_substep", h["max_substep"]), ("tendon.max_substep", t["max_substep"])):
        n = T / min(sub, dt)
        if n > MAX_STEPS:
            raise ParameterError(key, sub, f"a run of at most {MAX_STEPS:.0e} steps: duration / min(max_substep, "
                                 f"macro_step) = {n:.3g}", "s", problem="costs too much")


@functools.lru_cache(maxsize=64)   # an ensemble checks one hull for every seed
def _check_static_equilibrium(hull: HullProperties, hinge_height: float) -> None:
    """A hull that floats upright at a pitch it can hold and pulls its tendon taut: else no run starts
    (the FMUs would refuse it at t = 0, after being loaded)."""
    try:
        eq = stable_equilibrium(hull, hinge_height)
    except ValueError:
        # named by the scenario's keys that set it (the physics' own message knows no sections)
        raise ParameterError("hull.max_pitch", hull.max_pitch, "a hull that floats stably below it (none for "
                             f"hull.mass = {hull.mass:g} kg, hull.volume_factor = {hull.volume_factor:g}, "
                             f"hull.cm_height = {hull.cm_height:g} m, environment.water_density = "
                             f"{hull.water_density:g} kg/m3 on tendon.length = {hinge_height:g} m)", "rad",
                             problem="leaves no stable equilibrium") from None
    hs = hydrostatics(hull, hinge_height, eq.pitch)
    check_submergence(hull, hs, eq.pitch, 0.0)
    tension = hs.buoyancy - hull.mass * hull.g
    if tension <= 0.0:
        raise ParameterError("hull.mass", hull.mass, f"< buoyancy / g = {hs.buoyancy / hull.g:.4g} kg at rest "
                             f"(a taut tendon; the tension would be {tension:.4g} N)", "kg", problem="sinks the hull")


def step_warnings(sc: Scenario) -> list[str]:
    """What a scenario can run but should not be trusted for, with the number that says why."""
    out = []
    w, r = sc["waves"], sc["run"]
    if r["forcing"] != "none" and w["Hs"] > 0.0:
        period = 2 * math.pi / w["omega_max"]
        per = period / r["macro_step"]
        if per < STEPS_PER_WAVE_PERIOD:
            out.append(f"run.macro_step = {r['macro_step']:g} s gives {per:.3g} steps per period of the shortest "
                       f"wave ({period:.3g} s at waves.omega_max = {w['omega_max']:.4g} rad/s); below "
                       f"{STEPS_PER_WAVE_PERIOD} the coupling's error exceeds about 1 %")
    return out


def load_scenario(source: str) -> Scenario:
    """Read a preset by name or a TOML file, fill in the defaults, check every value."""
    raw, origin = _read(source)
    return scenario_from_data(raw, origin)


def _check_key(d: dict, section: str, k, origin: str) -> None:
    """Refuse a key [section] does not hold, with the hint where it moved or was replaced."""
    if section not in d:
        raise ScenarioError(f"{origin}: unknown section [{schema.key_text(section)}]: allowed {', '.join(d)}")
    if section == "hull" and k in RETIRED_HULL_KEYS:
        raise ScenarioError(f"{origin}: {RETIRED_HULL_KEYS[k]}")
    if section in ("hull", "tendon", "waves") and k in ENVIRONMENT_KEYS:
        raise ScenarioError(f"{origin}: {section}.{k} moved to [environment] {k}, the one value every "
                            "model reads (write it there once)")
    if k not in d[section]:
        raise ScenarioError(f"{origin}: unknown key {section}.{schema.key_text(k)}: allowed "
                            f"{', '.join(d[section])}")


def scenario_from_data(raw: dict, origin: str = "scenario") -> Scenario:
    """A scenario from ``raw`` ({section: {key: value}}, as read from TOML), the defaults filled in and
    every value checked; ``origin`` names it in errors."""
    d = copy.deepcopy(DEFAULTS)
    for section, values in raw.items():
        if section not in d:
            raise ScenarioError(f"{origin}: unknown section [{schema.key_text(section)}]: allowed {', '.join(d)}")
        if not isinstance(values, dict):
            raise ScenarioError(f"{origin}: [{section}] must be a table")
        for k, v in values.items():
            _check_key(d, section, k, origin)
            d[section][k] = v
    return _validate(d, origin)
