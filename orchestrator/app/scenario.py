"""Scenarios: what to run, as data. A preset (``orchestrator/app/presets/*.toml``) or a user's TOML file.

A scenario has the sections ``[scenario]`` (name, description), ``[hull]``,
``[tendon]``, ``[waves]`` (parameters of the FMUs, by their FMI names),
``[run]`` (the master's settings) and ``[build]`` (sizes fixed in the FMUs).
Anything not given takes the default below (the paper's values where the
paper gives one). Unknown keys are refused with their name.
"""
from __future__ import annotations

import copy
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from fmus.common.checks import ParameterError, check_choice, check_int, check_range
from fmus.common.parameters import declared, defaults
from fmus.hull.properties import HullProperties
from fmus.tendon.properties import SpringProperties, TendonProperties
from fmus.waves.current import CurrentProfile, profile_code
from fmus.waves.sea_parameters import SEA_PARAMETERS

__all__ = ["Scenario", "load_scenario", "preset_names", "ScenarioError", "DEFAULTS"]


class ScenarioError(ValueError):
    """A scenario that cannot be run: unknown preset, malformed TOML, a bad key or value."""


# Every key of [hull], [tendon] and [waves] is a parameter its model declares (fmus/common/parameters.py):
# the FMU parameter of the same name, with its default, unit and range.
_HULL_KEYS = tuple(p.name for p in declared(HullProperties, fmi_only=True))
_BEAM_KEYS = tuple(p.name for p in declared(TendonProperties, fmi_only=True))
_SPRING_KEYS = tuple(p.name for p in declared(SpringProperties))
# where a scenario's default differs from the FMU's: a run starts from rest, so its sea ramps in
SCENARIO_SEA_DEFAULTS = {"ramp_time": 20.0}

DEFAULTS = {
    "scenario": {"name": "custom", "description": ""},
    "hull": defaults(HullProperties),
    "tendon": {**defaults(TendonProperties), **defaults(SpringProperties), "model": "beam", "probe_height": 282.0},
    "waves": {**{p.name: p.default for p in SEA_PARAMETERS}, **SCENARIO_SEA_DEFAULTS},
    "run": {"duration": 600.0, "macro_step": 0.05, "output_interval": 0.1, "forcing": "all",
            "coupling": "auto", "coupling_iterations": 15, "coupling_rel_tol": 1e-6, "coupling_joint_tol": 1e-9,
            "coupling_beta": 0.5,
            "initial_offset": 0.0, "displaced_kinematics": False, "shape_interval": 0.0,
            "wave_evaluation": "local", "coupling_max_halvings": 4},
    "build": {"tendon_nodes": 50, "hull_strips": 10},
}

FORCING = ("none", "hull", "all")
WAVE_EVALUATION = ("local", "fmu")
"""Where the bodies' wave kinematics are computed: ``local`` (default), inside the hull and tendon
FMUs from the same sea parameters (no 240 values through FMI per step); ``fmu``, by the waves FMU,
connected to the bodies as in ``system.toml``. The same sea, bit for bit (tests/test_local_waves.py)."""
TENDON_MODELS = ("beam", "spring")


def preset_names() -> list[str]:
    return sorted(p.name[:-5] for p in resources.files("orchestrator.app.presets").iterdir() if p.name.endswith(".toml"))


def _read(source: str) -> tuple[dict, str]:
    path = Path(source)
    if source in preset_names():
        text = resources.files("orchestrator.app.presets").joinpath(f"{source}.toml").read_text()
        origin = f"preset {source}"
    elif path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise ScenarioError(f"scenario file not found: {source}")
        text, origin = path.read_text(), str(path)
    else:
        raise ScenarioError(f"unknown scenario {source!r}: give a preset ({', '.join(preset_names())}) "
                            "or a .toml file")
    try:
        return tomllib.loads(text), origin
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{origin}: malformed TOML: {exc}") from None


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
                    d[section][k] = v
        return _validate(d, self.origin)

    def hull_parameters(self) -> dict:
        return {k: self.data["hull"][k] for k in _HULL_KEYS}

    def tendon_parameters(self) -> dict:
        t = self.data["tendon"]
        keys = _SPRING_KEYS if t["model"] == "spring" else _BEAM_KEYS
        return {**{k: t[k] for k in keys}, "probe_height": t["probe_height"]}

    def hull_properties(self) -> HullProperties:
        """The hull of this scenario, with ``build.hull_strips`` strips."""
        return HullProperties.from_mapping({**self.hull_parameters(), "n_strips": self.data["build"]["hull_strips"]})

    def beam_properties(self) -> TendonProperties:
        """The beam tendon of this scenario, with ``build.tendon_nodes`` segments."""
        t = self.data["tendon"]
        return TendonProperties.from_mapping({**{k: t[k] for k in _BEAM_KEYS},
                                              "n_segments": self.data["build"]["tendon_nodes"]})

    def waves_parameters(self) -> dict:
        w = dict(self.data["waves"])
        if self.data["run"]["forcing"] == "none":
            w["Hs"] = 0.0
        return w


def _validate(d: dict, origin: str) -> Scenario:
    try:
        HullProperties.from_mapping({k: d["hull"][k] for k in _HULL_KEYS})
        TendonProperties.from_mapping({k: d["tendon"][k] for k in _BEAM_KEYS})
        SpringProperties(**{k: d["tendon"][k] for k in _SPRING_KEYS})
        check_choice("tendon.model", d["tendon"]["model"], TENDON_MODELS)
        check_range("tendon.probe_height", d["tendon"]["probe_height"], 0.0, d["tendon"]["length"], unit="m")
        w = d["waves"]
        check_range("waves.Hs", w["Hs"], 0.0, unit="m")
        # the profile by name or code; the FMUs take the code
        w["current_profile"] = profile_code(w["current_profile"])
        CurrentProfile(w["current_profile"], w["current_speed"], w["current_bottom_speed"], w["current_exponent"],
                       w["current_table"], w["depth"])
        check_int("waves.seed", w["seed"], 0, 2**63 - 1)
        check_int("waves.n_components", w["n_components"], 1)
        check_range("waves.depth", w["depth"], 0.0, lo_open=True, unit="m")
        r = d["run"]
        check_range("run.duration", r["duration"], 0.0, lo_open=True, unit="s")
        check_range("run.macro_step", r["macro_step"], 0.0, 10.0, lo_open=True, unit="s")
        check_range("run.output_interval", r["output_interval"], r["macro_step"], unit="s")
        check_choice("run.forcing", r["forcing"], FORCING)
        check_choice("run.wave_evaluation", r["wave_evaluation"], WAVE_EVALUATION)
        check_int("run.coupling_max_halvings", r["coupling_max_halvings"], 0, 12)
        if r["shape_interval"] != 0.0:
            check_range("run.shape_interval", r["shape_interval"], r["macro_step"], unit="s")
        check_int("run.coupling_iterations", r["coupling_iterations"], 0, 50)
        check_range("run.coupling_beta", r["coupling_beta"], 0.0, 2.0)
        check_range("run.coupling_rel_tol", r["coupling_rel_tol"], 0.0, 1.0)
        check_range("run.coupling_joint_tol", r["coupling_joint_tol"], 0.0, unit="m/s")
        from orchestrator.engine.coupling import SCHEMES
        check_choice("run.coupling", r["coupling"], SCHEMES)
        check_int("build.tendon_nodes", d["build"]["tendon_nodes"], 2, 2000)
        check_int("build.hull_strips", d["build"]["hull_strips"], 1, 1000)
        if abs(w["depth"] - d["hull"]["water_depth"]) > 1e-9:
            raise ParameterError("waves.depth", w["depth"], f"equal to hull.water_depth = {d['hull']['water_depth']}",
                                 "m", problem="disagrees with the hull")
        if d["tendon"]["length"] >= d["hull"]["water_depth"]:
            raise ParameterError("tendon.length", d["tendon"]["length"],
                                 f"< hull.water_depth = {d['hull']['water_depth']} m (the hinge is under water)", "m")
    except ParameterError as exc:
        raise ScenarioError(f"{origin}: {exc}") from None
    return Scenario(d, origin)


def load_scenario(source: str) -> Scenario:
    """Read a preset by name or a TOML file, fill in the defaults, check every value."""
    raw, origin = _read(source)
    d = copy.deepcopy(DEFAULTS)
    for section, values in raw.items():
        if section not in d:
            raise ScenarioError(f"{origin}: unknown section [{section}]: allowed {', '.join(d)}")
        if not isinstance(values, dict):
            raise ScenarioError(f"{origin}: [{section}] must be a table")
        for k, v in values.items():
            if k not in d[section]:
                raise ScenarioError(f"{origin}: unknown key {section}.{k}: allowed {', '.join(d[section])}")
            d[section][k] = v
    return _validate(d, origin)
