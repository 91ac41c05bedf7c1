"""The units this project writes into model descriptions and SSP files, as SI base-unit exponents."""

__all__ = ["BASE_UNITS"]

# SI base-unit exponents of the units this project uses (FMI 2.0 section 2.2.2).
BASE_UNITS = {
    "m": {"m": 1}, "s": {"s": 1}, "kg": {"kg": 1}, "rad": {"rad": 1},
    "m/s": {"m": 1, "s": -1}, "m/s2": {"m": 1, "s": -2}, "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2}, "N": {"kg": 1, "m": 1, "s": -2}, "N.m": {"kg": 1, "m": 2, "s": -2},
    "N/m": {"kg": 1, "s": -2}, "kg/m3": {"kg": 1, "m": -3}, "kg.m2": {"kg": 1, "m": 2},
    "m2": {"m": 2}, "m3": {"m": 3}, "m4": {"m": 4}, "Pa": {"kg": 1, "m": -1, "s": -2},
    "N.m2": {"kg": 1, "m": 3, "s": -2}, "m/N": {"kg": -1, "s": 2}, "m/(N.s)": {"kg": -1, "s": 1},
    "kg/s": {"kg": 1, "s": -1}, "1/s": {"s": -1},
}
