"""Buoyancy of the tilted, partly submerged cylinder (paper eq. 26, 33-34), exact for an oblique waterline.

The cylinder (radius R) is pinned at its bottom end at height X; its axis
leans by phi from the vertical. The axis meets the surface (height d + eta)
at the submerged axial length L_HS = (d + eta - X) / cos phi. A plane
waterline cuts the wall between L_HS - R tan phi and L_HS + R tan phi, so
while the bottom face is wet and the top dry the submerged volume is
exactly pi R^2 L_HS, and its centre lies at

    zeta_b = L_HS / 2 + R^2 tan^2 phi / (8 L_HS)   along the axis,
    xi_b   = R^2 tan phi / (4 L_HS)                across it (toward the low side),

whose horizontal distance from the hinge is the paper's moment arm

    l_b = ( DH^2 / (32 L_HS) (2 + tan^2 phi) + L_HS / 2 ) sin phi.

The volume factor f_V of the paper's section 6 scales the volume (and so
the buoyancy) but not the arm.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from fmus.common.checks import ModelAssumptionError
from fmus.hull.properties import HullProperties

__all__ = ["Hydrostatics", "hydrostatics", "check_submergence"]


@dataclass(frozen=True)
class Hydrostatics:
    submerged_length: float  # L_HS [m]
    volume: float            # V_HS [m3], with the volume factor
    buoyancy: float          # rho g V_HS [N]
    arm: float               # l_b [m]
    cb_axial: float          # zeta_b [m]
    cb_transverse: float     # xi_b [m]

    @property
    def moment(self) -> float:
        """Buoyancy moment about the hinge [N m], positive in +phi (it is restoring: opposite to phi)."""
        return -self.buoyancy * self.arm


def hydrostatics(p: HullProperties, hinge_height: float, phi: float, eta: float = 0.0) -> Hydrostatics:
    """Buoyancy of the hull with its hinge at ``hinge_height`` [m], pitch ``phi`` [rad], surface ``eta`` [m]."""
    c = math.cos(phi)
    t = math.tan(phi)
    L = (p.water_depth + eta - hinge_height) / c
    R2 = p.radius**2
    V = p.volume_factor * p.section_area * L
    Fb = p.water_density * p.g * V
    if L > 0:
        zeta = 0.5 * L + R2 * t * t / (8.0 * L)
        xi = R2 * t / (4.0 * L)
        arm = (p.outer_diameter**2 / (32.0 * L) * (2.0 + t * t) + 0.5 * L) * math.sin(phi)
    else:
        zeta = xi = arm = 0.0
    return Hydrostatics(L, V, Fb, arm, zeta, xi)


def check_submergence(p: HullProperties, hs: Hydrostatics, phi: float, time: float | None = None):
    """Stop when the hull leaves the model's range: top wet, bottom dry, or pitch beyond ``max_pitch``."""
    reach = p.radius * abs(math.tan(phi))
    if abs(phi) > p.max_pitch:
        raise ModelAssumptionError(f"hull pitch {phi:.4g} rad exceeds max_pitch = {p.max_pitch:.4g} rad",
                                   time=time, where="hull")
    if hs.submerged_length - reach <= 0.0:
        raise ModelAssumptionError(
            f"hull bottom out of the water: waterline at {hs.submerged_length - reach:.4g} m along the axis "
            f"(submerged length {hs.submerged_length:.4g} m, pitch {phi:.4g} rad)", time=time, where="hull bottom")
    if hs.submerged_length + reach >= p.length:
        raise ModelAssumptionError(
            f"hull top under water: waterline reaches {hs.submerged_length + reach:.4g} m along the axis, "
            f"hull length {p.length:.4g} m (pitch {phi:.4g} rad)", time=time, where="hull top")
