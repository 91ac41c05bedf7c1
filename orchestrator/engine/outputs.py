"""The output row of a run, defined once: its columns, their units and how they follow from a sample.

Every solver (the coupled FMUs, the explicit Jacobi exchange, the monolithic
reference) gives the same :class:`Sample` of the system's state; the row
written to ``timeseries.csv`` is :func:`output_row` of it. Coordinates: x up
from the sea floor, y along the waves (docs/hull.md).
"""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Sample", "columns", "probe_column", "output_row", "COLUMN_DOC", "DEFAULT_PROBE_HEIGHT"]

DEFAULT_PROBE_HEIGHT = 282.0

# name (with {probe} for the probe height), what it is
COLUMN_DOC = (
    ("time_s", "time [s]"),
    ("hull_surge_m", "surge of the hinge (the tendon top) [m]"),
    ("hull_heave_m", "height of the hinge above its unstretched-tendon height, = -setdown [m]"),
    ("hull_pitch_rad", "pitch from the vertical, positive leaning toward +y [rad]"),
    ("top_tension_N", "vertical force of the hull on the tendon top [N]"),
    ("eta_m", "surface elevation at y = 0 [m]"),
    ("tendon_surge_{probe}m_m", "surge of the tendon at the probe height [m]"),
    ("hinge_fy_N", "lateral force of the hull on the tendon top [N]"),
    ("hull_cm_surge_m", "surge of the hull's centre of mass [m]"),
    ("setdown_m", "tendon length minus the height of its top [m]"),
    ("joint_residual_m_s", "force/force schemes: the joint residual |g| of the step [m/s]"),
    ("force_residual_N", "motion/force schemes: the force residual |R - lam| of the step [N]"),
    ("energy_residual_J", "power the coupling put into the joint over the step, times the step [J]"),
    ("hull_top_wet", "1 while the waterline crosses the hull's top face or lies above it, else 0 [-]"),
    ("hull_bottom_dry", "1 while the waterline crosses the hull's bottom face or lies below it, else 0 [-]"),
)


def probe_column(probe_height: float = DEFAULT_PROBE_HEIGHT) -> str:
    return f"tendon_surge_{probe_height:g}m_m"


def columns(probe_height: float = DEFAULT_PROBE_HEIGHT) -> list[str]:
    return [name.format(probe=f"{probe_height:g}") for name, _ in COLUMN_DOC]


@dataclass
class Sample:
    """The state of the system at one instant, as every solver can give it (SI units)."""

    hinge_x: float            # hinge height above the sea floor [m]
    hinge_y: float            # hinge surge [m]
    pitch: float              # [rad]
    cm_y: float               # surge of the centre of mass [m]
    top_fx: float             # vertical force on the tendon top [N]
    top_fy: float             # lateral force on the tendon top [N]
    eta: float                # surface elevation at y = 0 [m]
    probe_y: float            # tendon surge at the probe height [m]
    setdown: float            # [m]
    joint_residual: float = 0.0
    force_residual: float = 0.0
    energy_residual: float = 0.0
    top_wet: float = 0.0      # 1 while the hull's top face is (partly) under water, else 0
    bottom_dry: float = 0.0   # 1 while the hull's bottom face is (partly) out of the water, else 0


def output_row(t: float, s: Sample, tendon_length: float, probe: str) -> dict:
    """The row of ``timeseries.csv`` at time t [s]; ``probe`` is the probe's column name."""
    return {"time_s": t, "hull_surge_m": s.hinge_y, "hull_heave_m": s.hinge_x - tendon_length,
            "hull_pitch_rad": s.pitch, "top_tension_N": s.top_fx, "eta_m": s.eta, probe: s.probe_y,
            "hinge_fy_N": s.top_fy, "hull_cm_surge_m": s.cm_y, "setdown_m": s.setdown,
            "joint_residual_m_s": s.joint_residual, "force_residual_N": s.force_residual,
            "energy_residual_J": s.energy_residual, "hull_top_wet": s.top_wet, "hull_bottom_dry": s.bottom_dry}
