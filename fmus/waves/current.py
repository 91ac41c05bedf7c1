"""A steady current: its speed along +y [m/s] as a function of the height above the sea floor.

Profiles (``current_profile``, an integer so that it travels through every FMI tool):

- 0 ``none``: no current;
- 1 ``uniform``: ``current_speed`` at every depth;
- 2 ``linear``: from ``current_speed`` at the mean water level to ``current_bottom_speed`` at the
  sea floor;
- 3 ``power``: ``current_speed (x / d)^current_exponent``, x the height above the sea floor and d
  the depth (the 1/7 power law of a tidal current; HydroDyn's sub-surface current);
- 4 ``table``: piecewise linear in the depth below the mean level through the points of
  ``current_table`` ("depth:speed depth:speed ...", depths in m, speeds in m/s), constant beyond
  its ends.

Above the mean water level the current is its surface speed, where the wave model leaves a station
wet. It adds to the waves' horizontal velocity after the stretching (which applies to the wave part
only, as in HydroDyn); it has no acceleration. Morison drag then acts on the velocity relative to
the body, current included.
"""
from __future__ import annotations

import numpy as np

from fmus.common.checks import ParameterError, check_int, check_range
from fmus.common.jit import kernel

__all__ = ["CURRENT_PROFILES", "CurrentProfile", "parse_table", "add_current", "profile_code", "MAX_CURRENT_SPEED"]

CURRENT_PROFILES = ("none", "uniform", "linear", "power", "table")


def profile_code(value) -> int:
    """The integer code of a profile given by name or code."""
    if isinstance(value, str):
        if value not in CURRENT_PROFILES:
            raise ParameterError("current_profile", value, "one of " + ", ".join(map(repr, CURRENT_PROFILES))
                                 + " or their codes 0-4", problem="is not a known profile")
        return CURRENT_PROFILES.index(value)
    return check_int("current_profile", value, 0, len(CURRENT_PROFILES) - 1)


MAX_CURRENT_SPEED = 10.0
"""The largest current speed [m/s] of any profile key or table point (ocean currents stay below 3 m/s;
10 allows a tidal race with margin)."""


def parse_table(text: str) -> tuple[np.ndarray, np.ndarray]:
    """(depths below the mean level [m], speeds [m/s]) of ``current_table``, depths increasing."""
    z, u = [], []
    for item in str(text).replace(",", " ").split():
        try:
            a, b = item.split(":")
            z.append(float(a))
            u.append(float(b))
        except ValueError:
            raise ParameterError("current_table", text, "pairs depth:speed separated by spaces, "
                                 "for example '0:1.0 100:0.5 500:0'", problem="cannot be read") from None
    if not z:
        raise ParameterError("current_table", text, "at least one pair depth:speed", problem="is empty")
    z, u = np.array(z), np.array(u)
    if not (np.all(np.isfinite(z)) and np.all(np.isfinite(u))):
        raise ParameterError("current_table", text, "finite depths and speeds", problem="is not finite")
    if np.any(np.abs(u) > MAX_CURRENT_SPEED):
        raise ParameterError("current_table", text, f"speeds in [-{MAX_CURRENT_SPEED:g}, {MAX_CURRENT_SPEED:g}] m/s, "
                             "as current_speed", problem="is out of range")
    if np.any(np.diff(z) <= 0) or z[0] < 0:
        raise ParameterError("current_table", text, "depths >= 0 m, increasing", problem="is not ordered")
    return z, u


class CurrentProfile:
    """The current of the ``current_*`` sea parameters, in water of depth ``depth`` [m]."""

    def __init__(self, profile=0, speed: float = 0.0, bottom_speed: float = 0.0, exponent: float = 1 / 7,
                 table: str = "", depth: float = 500.0):
        self.code = profile_code(profile)
        self.speed = check_range("current_speed", speed, -MAX_CURRENT_SPEED, MAX_CURRENT_SPEED, unit="m/s")
        self.bottom_speed = check_range("current_bottom_speed", bottom_speed, -MAX_CURRENT_SPEED, MAX_CURRENT_SPEED,
                                        unit="m/s")
        self.exponent = check_range("current_exponent", exponent, 0.0, 2.0, lo_open=True)
        self.depth = float(depth)
        self.table_z, self.table_u = parse_table(table) if self.code == 4 else (np.zeros(1), np.zeros(1))

    @property
    def active(self) -> bool:
        return self.code != 0

    def speed_at(self, x) -> np.ndarray:
        """The current [m/s] at heights ``x`` [m] above the sea floor (below the mean level)."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        u = np.zeros_like(x)
        wet = np.ones_like(x)
        add_current(self.code, self.speed, self.bottom_speed, self.exponent, self.table_z, self.table_u,
                    self.depth, np.minimum(x, self.depth), u, wet, wet, wet)
        return u


@kernel
def add_current(code, speed, bottom_speed, exponent, tz, tu, depth, x, u, w, du, dw):
    """u += the current at heights x [m] (the stations above the mean level get the surface speed
    where the waves leave them wet, that is where any of u, w, du, dw is not zero)."""
    if code == 0:
        return
    for i in range(x.size):
        xi = x[i]
        if xi > depth:
            if u[i] == 0.0 and w[i] == 0.0 and du[i] == 0.0 and dw[i] == 0.0:
                continue      # dry
            xi = depth
        z = depth - xi            # depth below the mean level
        if code == 1:
            c = speed
        elif code == 2:
            c = speed + (bottom_speed - speed) * z / depth
        elif code == 3:
            c = speed * (max(xi, 0.0) / depth) ** exponent
        else:
            if z <= tz[0]:
                c = tu[0]
            elif z >= tz[-1]:
                c = tu[-1]
            else:
                j = 0
                while tz[j + 1] < z:
                    j += 1
                f = (z - tz[j]) / (tz[j + 1] - tz[j])
                c = tu[j] + f * (tu[j + 1] - tu[j])
        u[i] += c
