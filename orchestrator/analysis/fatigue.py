"""Fatigue: rainflow counting (ASTM E1049-85, the ``rainflow`` package), an S-N curve and Miner's sum.

The default S-N curve is DNV-RP-C203's curve D for steel in seawater with cathodic protection (its
Table 2-2): ``log10 N = log10 a - m log10 S`` with S the stress range in MPa, m = 3 and
log10 a = 11.764 up to 10^6 cycles, m = 5 and log10 a = 15.606 beyond. Its parameters are a
dataclass, so a user gives another curve (a tendon connector's own) without touching the code.
No mean-stress correction, no thickness correction: as the recommended practice for welded steel.

Miner's damage of a record is ``sum n_i / N(S_i)`` over its rainflow cycles (half cycles count half);
over a year it is that times the year over the record's duration, the usual extrapolation of a
stationary sea state.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["SNCurve", "DNV_D_SEAWATER_CP", "rainflow_ranges", "miner_damage", "SECONDS_PER_YEAR"]

SECONDS_PER_YEAR = 365.25 * 86400.0


@dataclass(frozen=True)
class SNCurve:
    """A two-slope S-N curve: ``N = a1 S^-m1`` for N up to ``n_knee``, ``N = a2 S^-m2`` beyond (S in MPa)."""
    log_a1: float = 11.764
    m1: float = 3.0
    log_a2: float = 15.606
    m2: float = 5.0
    n_knee: float = 1e6
    name: str = "DNV-RP-C203 D, seawater with cathodic protection"

    def cycles_to_failure(self, range_mpa) -> np.ndarray:
        """N(S) for stress ranges S [MPa] (inf for S = 0)."""
        S = np.asarray(range_mpa, float)
        with np.errstate(divide="ignore"):
            n1 = 10.0 ** (self.log_a1 - self.m1 * np.log10(S))
            n2 = 10.0 ** (self.log_a2 - self.m2 * np.log10(S))
        return np.where(S <= 0, np.inf, np.where(n1 <= self.n_knee, n1, n2))


DNV_D_SEAWATER_CP = SNCurve()


def rainflow_ranges(series) -> tuple[np.ndarray, np.ndarray]:
    """The rainflow cycles of ``series``: their ranges and counts (0.5 for a half cycle)."""
    import rainflow
    cyc = rainflow.count_cycles(np.asarray(series, float))
    if not cyc:
        return np.empty(0), np.empty(0)
    r, n = np.array(cyc, float).T
    return r, n


def miner_damage(stress_pa, duration_s: float, curve: SNCurve = DNV_D_SEAWATER_CP) -> dict:
    """Miner's damage of a stress history [Pa] lasting ``duration_s``: ``damage`` over the record,
    ``damage_per_year``, ``life_years`` (its inverse: the years to a damage of one in this sea state),
    ``cycles`` counted and the ``equivalent_range_mpa`` (the constant range of
    the same count and damage on the first slope)."""
    r, n = rainflow_ranges(stress_pa)
    S = r / 1e6
    d = float(np.sum(n / curve.cycles_to_failure(S))) if r.size else 0.0
    count = float(n.sum()) if r.size else 0.0
    eq = (float(np.sum(n * S ** curve.m1)) / count) ** (1 / curve.m1) if count else 0.0
    per_year = d * SECONDS_PER_YEAR / duration_s if duration_s > 0 else math.nan
    life = 1.0 / per_year if math.isfinite(per_year) and per_year > 0 else math.inf
    return {"damage": d, "damage_per_year": per_year, "life_years": life, "cycles": count,
            "equivalent_range_mpa": eq, "sn_curve": curve.name}
