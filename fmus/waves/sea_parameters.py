"""The parameters that define a sea, declared once: for the waves FMU, and for the body FMUs that
evaluate the same sea at their own stations (``local_waves``).

Each entry is a :class:`~fmus.common.parameters.Parameter`. ``make_wave_field`` builds the
``WaveField`` from a mapping of these names; ``Hs = 0`` is calm water (a field of no components).
"""
from __future__ import annotations

import math

import numpy as np

from fmus.common.checks import ParameterError
from fmus.common.parameters import Parameter, declare_on, fmi_values
from fmus.waves.current import MAX_CURRENT_SPEED, CurrentProfile, profile_code
from fmus.waves.spectra import TabulatedSpectrum, parse_pairs
from fmus.waves.wave_field import WaveField, make_spectrum, regular_wave, wave_from_series

__all__ = ["SEA_PARAMETERS", "make_wave_field", "declare_sea_parameters", "applied_sea", "sea_values",
           "sea_fmi_values"]

SEA_STATES = ("pierson-moskowitz", "jonswap", "regular", "table", "series")

SEA_PARAMETERS = (
    Parameter("spectrum", "pierson-moskowitz", "", "Sea state: pierson-moskowitz or jonswap (random, Borgman); "
              "regular (an Airy wave of height Hs and period Tp); table (the spectrum of spectrum_table); series "
              "(the elevation record of elevation_series)", str, choices=SEA_STATES),
    Parameter("Hs", 9.0, "m", "Significant wave height (regular: the wave height H, crest to trough); 0 gives calm "
              "water; not used by table and series", float, 0.0, 30.0),
    Parameter("Tp", 0.0, "s", "JONSWAP peak period, 0 taking the paper's PM peak for Hs; regular: the period",
              float, 0.0, 40.0),
    Parameter("gamma", 3.3, "", "JONSWAP peak-enhancement factor, in [1, 20]; 0 takes the DNV-RP-C205 / "
              "IEC 61400-3 value for Hs and Tp", float, 0.0, 20.0),
    Parameter("n_components", 200, "", "Number of Borgman components N", int, 1, 20000),
    Parameter("omega_max", 2 * math.pi, "rad/s", "Terminal frequency F of the spectrum", float, 0.0, 100.0,
              lo_open=True),
    Parameter("depth", 500.0, "m", "Water depth d (mean water level above the sea floor)", float, 0.0, 12000.0,
              lo_open=True),
    Parameter("g", 9.81, "m/s2", "Gravitational acceleration", float, 0.0, 30.0, lo_open=True),
    # an FMI Integer is 32-bit signed: a larger seed could not reach the FMUs unchanged
    Parameter("seed", 1, "", "Seed of the random phases (PCG64 raw stream)", int, 0, 2**31 - 1),
    Parameter("stretching", "wheeler", "", "Kinematics above the MWL: wheeler, none or vertical", str,
              choices=("wheeler", "none", "vertical")),
    Parameter("frequency_rule", "median", "", "Band frequency: median (energy) or upper (paper)", str,
              choices=("median", "upper")),
    Parameter("ramp_time", 0.0, "s", "Half-cosine ramp-in time of the sea (0: none)", float, 0.0, 1e5),
    Parameter("current_profile", 0, "", "Steady current: 0 none, 1 uniform, 2 linear, 3 power law, 4 table "
              "(fmus/waves/current.py)", int, 0, 4),
    Parameter("current_speed", 0.0, "m/s", "Current at the mean water level, along +y", float, -MAX_CURRENT_SPEED,
              MAX_CURRENT_SPEED),
    Parameter("current_bottom_speed", 0.0, "m/s", "Linear profile: current at the sea floor", float,
              -MAX_CURRENT_SPEED, MAX_CURRENT_SPEED),
    Parameter("current_exponent", 1 / 7, "", "Power-law profile: U (x / d)^exponent", float, 0.0, 5.0,
              lo_open=True),
    Parameter("current_table", "", "", "Table profile: 'depth:speed ...' (m below the mean level, m/s)", str),
    Parameter("spectrum_table", "", "", "spectrum = table: 'f:S ...', frequency [Hz] and density [m2/Hz] pairs, "
              "linear between them", str),
    Parameter("elevation_series", "", "", "spectrum = series: 't:eta ...', uniform times [s] and elevations [m] "
              "at y = 0, reproduced by its Fourier components up to omega_max", str),
)
"""The sea's parameters; the FMUs and the scenario check them against these ranges (finite: what a
user could mean; a seed fits the 32-bit FMI Integer that carries it)."""


def make_wave_field(values: dict) -> WaveField:
    """The sea of ``values`` (a mapping with every name of ``SEA_PARAMETERS``; a choice by name or code)."""
    v = {**values, **{p.name: p.name_of(values[p.name]) for p in SEA_PARAMETERS if p.choices}}
    for p in SEA_PARAMETERS:
        p.check(v[p.name])
    current = CurrentProfile(v["current_profile"], v["current_speed"], v["current_bottom_speed"],
                             v["current_exponent"], v["current_table"], v["depth"])
    kind = v["spectrum"]
    common = dict(depth=v["depth"], g=v["g"], stretching=v["stretching"], ramp_time=v["ramp_time"],
                  current=current if current.active else None)
    for name, own in (("spectrum_table", "table"), ("elevation_series", "series")):
        if v[name] and kind != own:
            raise ParameterError(name, "a table", f"empty unless spectrum = {own}", problem="is given for another sea state")
    if kind in ("regular", "table", "series") and v["gamma"] != 3.3:
        raise ParameterError("gamma", v["gamma"], f"3.3 (unused) with spectrum = {kind}", problem="applies to jonswap only")
    if kind in ("table", "series") and v["Tp"] != 0.0:
        raise ParameterError("Tp", v["Tp"], f"0 with spectrum = {kind} (the table sets it)", "s", "is not used")
    if kind in ("table", "series") and v["Hs"] != 0.0:
        raise ParameterError("Hs", v["Hs"], f"0 with spectrum = {kind} (its {'table' if kind == 'table' else 'record'} "
                             "sets it: 4 sqrt(m0), recorded as the applied Hs)", "m", "is not used")
    _check_current_keys(v)
    _check_spectrum_keys(v)
    if kind == "regular":
        if v["Hs"] == 0.0:
            return WaveField(None, **common)
        return regular_wave(v["Hs"], v["Tp"], **common)
    if kind == "series":
        t, eta = parse_pairs("elevation_series", v["elevation_series"], "t:eta (s, m)")
        return wave_from_series(t, eta, omega_max=v["omega_max"], **common)
    if kind == "table":
        spectrum = TabulatedSpectrum(*parse_pairs("spectrum_table", v["spectrum_table"], "f:S (Hz, m2/Hz)"))
    else:
        spectrum = None if v["Hs"] == 0.0 else make_spectrum(kind, v["Hs"], v["Tp"], v["gamma"], v["g"])
    return WaveField(spectrum, n_components=int(v["n_components"]), omega_max=v["omega_max"],
                     seed=int(v["seed"]), frequency_rule=v["frequency_rule"], **common)


CURRENT_KEYS_OF = {0: (), 1: ("current_speed",), 2: ("current_speed", "current_bottom_speed"),
                   3: ("current_speed", "current_exponent"), 4: ("current_table",)}
"""The ``current_*`` keys each current profile reads (``current_profile``'s code): another one set away
from its default would be accepted and ignored."""


def _check_current_keys(v: dict) -> None:
    code = profile_code(v["current_profile"])
    for p in SEA_PARAMETERS:
        if (p.name.startswith("current_") and p.name != "current_profile" and p.name not in CURRENT_KEYS_OF[code]
                and v[p.name] != p.default):
            users = [c for c, keys in CURRENT_KEYS_OF.items() if p.name in keys]
            raise ParameterError(p.name, v[p.name], f"its default {p.default!r} with current_profile = {code}, which "
                                 f"does not read it (current_profile {' or '.join(map(str, users))} does)", p.unit,
                                 "is not used")


SPECTRUM_READS = {
    "pierson-moskowitz": ("Hs", "n_components", "omega_max", "seed", "frequency_rule"),
    "jonswap": ("Hs", "Tp", "gamma", "n_components", "omega_max", "seed", "frequency_rule"),
    "regular": ("Hs", "Tp"),
    "table": ("spectrum_table", "n_components", "omega_max", "seed", "frequency_rule"),
    "series": ("elevation_series", "omega_max"),
}
"""The keys of the sea state each ``spectrum`` reads: a regular wave or a given record has no random
phases (no seed, no components), so a seed beside one would be accepted and ignored (an ensemble
of seeds the same run under other names)."""
_PHASE_KEYS = ("n_components", "omega_max", "seed", "frequency_rule")
"""Checked here; Hs, Tp, gamma and the tables have checks of their own above (their unused value is 0 or
3.3 or empty, not their default)."""


def _check_spectrum_keys(v: dict) -> None:
    kind = v["spectrum"]
    for p in SEA_PARAMETERS:
        if p.name in _PHASE_KEYS and p.name not in SPECTRUM_READS[kind] and v[p.name] != p.default:
            users = [k for k, keys in SPECTRUM_READS.items() if p.name in keys]
            raise ParameterError(p.name, v[p.name], f"its default {p.default!r} with spectrum = {kind}, which does not "
                                 f"read it (spectrum {' or '.join(users)} does)", p.unit, "is not used")


def applied_sea(values: dict) -> dict:
    """The sea as :func:`make_wave_field` makes it from ``values``, in numbers a reader needs (None where a
    value does not apply): ``spectrum``; ``Hs_m`` (the table's or the record's own, 4 sqrt(m0), where
    ``waves.Hs`` is not used); ``Tp_s`` and ``peak_frequency_Hz`` (resolved: JONSWAP's Tp = 0 is the PM
    peak of its Hs, the table's peak is its largest ordinate); ``gamma`` (resolved: 0 is DNV's value);
    ``seed``; ``steepness`` (2 pi Hs / (g Tp^2))."""
    kind = values["spectrum"]
    out = {"spectrum": kind, "Hs_m": None, "Tp_s": None, "peak_frequency_Hz": None, "gamma": None,
           "seed": int(values["seed"]), "steepness": None}
    g = float(values["g"])
    if kind == "series":
        _t, eta = parse_pairs("elevation_series", values["elevation_series"], "t:eta (s, m)")
        out["Hs_m"] = float(4.0 * np.std(eta))
        return out
    if kind == "table":
        spec = TabulatedSpectrum(*parse_pairs("spectrum_table", values["spectrum_table"], "f:S (Hz, m2/Hz)"))
        hs, wp = float(spec.Hs), float(spec.peak_frequency)
    elif kind == "regular" or values["Hs"] == 0.0:
        hs = float(values["Hs"])
        wp = 2 * math.pi / float(values["Tp"]) if kind == "regular" and values["Tp"] > 0 else None
    else:
        spec = make_spectrum(kind, values["Hs"], values["Tp"], values["gamma"], g)
        hs, wp = float(values["Hs"]), float(spec.peak_frequency)
        if kind == "jonswap":
            out["gamma"] = float(spec.gamma)
    out["Hs_m"] = hs
    if wp:
        tp = 2 * math.pi / wp
        out.update(Tp_s=tp, peak_frequency_Hz=wp / (2 * math.pi), steepness=2 * math.pi * hs / (g * tp * tp))
    return out


def declare_sea_parameters(slave, prefix: str = "", what: str = ""):
    """Declare every sea parameter on an FMU adapter (``TlpSlave.parameter``), named ``prefix + name``."""
    declare_on(slave, SEA_PARAMETERS, prefix, what)


def sea_values(slave, prefix: str = "") -> dict:
    """The sea parameters of an adapter, by their unprefixed names, each choice by its name."""
    return {p.name: p.name_of(getattr(slave, prefix + p.name)) if p.choices else getattr(slave, prefix + p.name)
            for p in SEA_PARAMETERS}


def sea_fmi_values(values: dict, prefix: str = "") -> dict:
    """A sea's values (named ``prefix + name``) as an FMU takes them: each choice as its Integer code."""
    return fmi_values(SEA_PARAMETERS, values, prefix)
