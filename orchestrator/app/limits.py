"""Where a scenario's numbers leave physics that holds for real steel: warnings computed before the run and
kept in ``run.json`` (``physical_limits``), and the fatigue life a run's tension gives.

The paper's tendon section (outer 0.6096 m, inner 0.5890 m: 0.0194 m2 of steel) carries the paper's
top tension of about 53 MN, a mean axial stress of about 2.7 GPa, several times the yield stress of any
structural steel; the paper did not size it. The model is elastic and runs on, and its dynamics hold
for the section's stiffness; its stresses, and any fatigue life from them, do not describe a tendon
that could be built. The presets keep the paper's section on purpose and are warned about
(docs/tendon.md, "The paper's section and real steel").
"""
from __future__ import annotations

from fmus.hull.equilibrium import stable_equilibrium
from fmus.hull.hydrostatics import hydrostatics

__all__ = ["static_top_tension", "mean_axial_stress", "physical_limit_warnings", "fatigue_start", "fatigue_life"]


def static_top_tension(sc) -> float:
    """The top tension [N] of the scenario's hull at rest (its buoyancy less its weight, at the upright
    equilibrium the scenario's checks found)."""
    hull = sc.hull_properties()
    eq = stable_equilibrium(hull, sc["tendon"]["length"])
    return float(hydrostatics(hull, sc["tendon"]["length"], eq.pitch).buoyancy - hull.mass * hull.g)


def mean_axial_stress(sc) -> float | None:
    """The beam tendon's mean axial stress at its top [Pa]: the static top tension over the steel area
    (the effective tension; the wall tension differs from it by the external pressure's share, which
    is small at the top). None for the massless spring, which has no section."""
    if sc["tendon"]["model"] != "beam":
        return None
    return static_top_tension(sc) / sc.beam_properties().steel_area


def physical_limit_warnings(sc) -> list[str]:
    """One line per limit the scenario exceeds, with the numbers: the mean axial stress against
    ``tendon.yield_stress``."""
    out = []
    s = mean_axial_stress(sc)
    fy = float(sc["tendon"]["yield_stress"])
    if s is not None and s > fy:
        out.append(f"the tendon's mean axial stress at rest is {s / 1e6:.4g} MPa ({static_top_tension(sc) / 1e6:.4g} MN "
                   f"on {sc.beam_properties().steel_area:.4g} m2 of steel), {s / fy:.2g} times tendon.yield_stress = "
                   f"{fy / 1e6:.4g} MPa: a real steel section would yield. The dynamics hold for the section's "
                   "stiffness; its stresses and fatigue life do not (the paper's section does this on purpose: "
                   "docs/tendon.md)")
    return out


def fatigue_start(sc) -> float:
    """Where a run's fatigue count begins [s]: the end of the sea's ramp (0 in free vibration). The one
    window of run.json's ``fatigue``, of results.nc's axial and per-node damage, and the start of an
    ensemble's (which cuts its start-up transient later still, ``start``)."""
    return 0.0 if sc["run"]["forcing"] == "none" else float(sc["waves"]["ramp_time"])


def fatigue_life(sc, t, tension, start: float | None = None) -> dict | None:
    """Miner's damage of the top tension's axial stress T / A_steel (the tendon's section, whichever
    tendon model carried the tension) over ``t`` >= ``start`` [s] (default :func:`fatigue_start`): the
    damage, its rate [1/year], the life it gives [years], the equivalent stress range [MPa], the window
    and the S-N curve's name; None for a record too short or not finite there. The axial stress is the
    same at every height (the net buoyancy only shifts the mean), so one number holds for the tendon."""
    import numpy as np

    from orchestrator.analysis.fatigue import DNV_D_SEAWATER_CP, miner_damage
    t, tension = np.asarray(t, float), np.asarray(tension, float)
    keep = t >= (fatigue_start(sc) if start is None else float(start))
    if keep.sum() < 3 or not np.all(np.isfinite(tension[keep])):
        return None
    window = float(t[keep][-1] - t[keep][0])
    d = miner_damage(tension[keep] / sc.beam_properties().steel_area, window)
    return {"damage": float(d["damage"]), "damage_per_year": float(d["damage_per_year"]),
            "life_years": float(d["life_years"]), "equivalent_range_MPa": float(d["equivalent_range_mpa"]),
            "from_s": float(t[keep][0]), "window_s": window, "sn_curve": DNV_D_SEAWATER_CP.name,
            "stress": "top tension / steel area, rainflow (ASTM E1049-85)"}
