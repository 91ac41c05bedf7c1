"""The parameters that define a sea, declared once: for the waves FMU, and for the body FMUs that
evaluate the same sea at their own stations (``local_waves``).

Each entry is a :class:`~fmus.common.parameters.Parameter`. ``make_wave_field`` builds the
``WaveField`` from a mapping of these names; ``Hs = 0`` is calm water (a field of no components).
"""
from __future__ import annotations

import math

from fmus.common.parameters import Parameter, declare_on
from fmus.waves.current import CurrentProfile
from fmus.waves.wave_field import WaveField, make_spectrum

__all__ = ["SEA_PARAMETERS", "make_wave_field", "declare_sea_parameters"]

SEA_PARAMETERS = (
    Parameter("spectrum", "pierson-moskowitz", "", "Spectrum: pierson-moskowitz or jonswap", str,
              choices=("pierson-moskowitz", "jonswap")),
    Parameter("Hs", 9.0, "m", "Significant wave height; 0 gives calm water", float, 0.0, 30.0),
    Parameter("Tp", 0.0, "s", "JONSWAP peak period; 0 takes the paper's PM peak for Hs", float, 0.0, 40.0),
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
    Parameter("current_speed", 0.0, "m/s", "Current at the mean water level, along +y", float, -10.0, 10.0),
    Parameter("current_bottom_speed", 0.0, "m/s", "Linear profile: current at the sea floor", float, -10.0, 10.0),
    Parameter("current_exponent", 1 / 7, "", "Power-law profile: U (x / d)^exponent", float, 0.0, 5.0,
              lo_open=True),
    Parameter("current_table", "", "", "Table profile: 'depth:speed ...' (m below the mean level, m/s)", str),
)
"""The sea's parameters; the FMUs and the scenario check them against these ranges (finite: what a
user could mean; a seed fits the 32-bit FMI Integer that carries it)."""


def make_wave_field(values: dict) -> WaveField:
    """The sea of ``values`` (a mapping with every name of ``SEA_PARAMETERS``)."""
    v = values
    for p in SEA_PARAMETERS:
        p.check(v[p.name])
    spectrum = None if v["Hs"] == 0.0 else make_spectrum(v["spectrum"], v["Hs"], v["Tp"], v["gamma"], v["g"])
    current = CurrentProfile(v["current_profile"], v["current_speed"], v["current_bottom_speed"],
                             v["current_exponent"], v["current_table"], v["depth"])
    return WaveField(spectrum, n_components=int(v["n_components"]), omega_max=v["omega_max"], depth=v["depth"],
                     seed=int(v["seed"]), frequency_rule=v["frequency_rule"], stretching=v["stretching"],
                     g=v["g"], ramp_time=v["ramp_time"], current=current if current.active else None)


def declare_sea_parameters(slave, prefix: str = "", what: str = ""):
    """Declare every sea parameter on an FMU adapter (``TlpSlave.parameter``), named ``prefix + name``."""
    declare_on(slave, SEA_PARAMETERS, prefix, what)


def sea_values(slave, prefix: str = "") -> dict:
    """The sea parameters of an adapter, by their unprefixed names."""
    return {p.name: getattr(slave, prefix + p.name) for p in SEA_PARAMETERS}
