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
from fmus.common.jit import kernel
from fmus.hull.properties import HullProperties

__all__ = ["Hydrostatics", "hydrostatics", "buoyancy", "check_submergence", "check_submergence_length",
           "submergence_code"]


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


@kernel
def buoyancy(depth, eta, rho_g_fv_area, radius, diameter, hinge_height, phi):
    """Submerged length L_HS [m], volume-scaled buoyancy [N], moment arm l_b [m] and the centre of
    buoyancy (zeta_b, xi_b) [m], with the derivatives of (L_HS, buoyancy, buoyancy moment) in the
    hinge height X and the pitch phi: the formulas of the module docstring, and their tangent.

    Returns (L, Fb, arm, zeta_b, xi_b, dL_dX, dL_dphi, dFb_dX, dFb_dphi, dMom_dX, dMom_dphi),
    the moment being -Fb l_b [N m] (positive in +phi).
    """
    c = math.cos(phi)
    s = math.sin(phi)
    t = math.tan(phi)
    L = (depth + eta - hinge_height) / c
    Fb = rho_g_fv_area * L
    dL_dX = -1.0 / c
    dL_dphi = L * t
    if L > 0:
        R2 = radius * radius
        B = diameter * diameter / 32.0
        zeta = 0.5 * L + R2 * t * t / (8.0 * L)
        xi = R2 * t / (4.0 * L)
        arm = (B / L * (2.0 + t * t) + 0.5 * L) * s
        darm_dL = (-B * (2.0 + t * t) / (L * L) + 0.5) * s
        darm_dphi_L = B / L * 2.0 * t * (1.0 + t * t) * s + (B / L * (2.0 + t * t) + 0.5 * L) * c
    else:
        zeta = xi = arm = darm_dL = darm_dphi_L = 0.0
    dFb_dX = rho_g_fv_area * dL_dX
    dFb_dphi = rho_g_fv_area * dL_dphi
    dM_dX = -(dFb_dX * arm + Fb * darm_dL * dL_dX)
    dM_dphi = -(dFb_dphi * arm + Fb * (darm_dL * dL_dphi + darm_dphi_L))
    return L, Fb, arm, zeta, xi, dL_dX, dL_dphi, dFb_dX, dFb_dphi, dM_dX, dM_dphi


def hydrostatics(p: HullProperties, hinge_height: float, phi: float, eta: float = 0.0) -> Hydrostatics:
    """Buoyancy of the hull with its hinge at ``hinge_height`` [m], pitch ``phi`` [rad], surface ``eta`` [m]."""
    L, Fb, arm, zeta, xi = buoyancy(p.water_depth, float(eta), p.water_density * p.g * p.volume_factor
                                    * p.section_area, p.radius, p.outer_diameter, float(hinge_height),
                                    float(phi))[:5]
    return Hydrostatics(L, p.volume_factor * p.section_area * L, Fb, arm, zeta, xi)


def waterline_surge(water_depth: float, hinge_height: float, hinge_surge: float, phi: float) -> float:
    """The horizontal position [m] where the hull's axis crosses the mean water level: where the hull
    takes the surface elevation its buoyancy and submergence use (the paper's eq. 33 takes eta at
    the hull; linear wave theory evaluates it at the mean level)."""
    return float(hinge_surge + (water_depth - hinge_height) * math.tan(phi))


def check_submergence(p: HullProperties, hs: Hydrostatics, phi: float, time: float | None = None):
    """Stop when the hull leaves the model's range: top wet, bottom dry, or pitch beyond ``max_pitch``."""
    check_submergence_length(p, hs.submerged_length, phi, time)


@kernel
def submergence_code(radius, length, max_pitch, submerged_length, phi):
    """0 where the hull is in the model's range; 1 for |pitch| above max_pitch, 2 for the bottom out of
    the water, 3 for the top under it (``check_submergence_length`` gives the message)."""
    reach = radius * abs(math.tan(phi))
    if not abs(phi) <= max_pitch:
        return 1
    if not submerged_length - reach > 0.0:
        return 2
    if not submerged_length + reach < length:
        return 3
    return 0


def check_submergence_length(p: HullProperties, submerged_length: float, phi: float, time: float | None = None):
    """``check_submergence`` for a submerged length L_HS [m] along the axis."""
    code = submergence_code(p.radius, p.length, p.max_pitch, float(submerged_length), float(phi))
    if code == 0:
        return
    reach = p.radius * abs(math.tan(phi))
    L = submerged_length
    if code == 1:
        raise ModelAssumptionError(f"hull pitch {phi:.4g} rad exceeds max_pitch = {p.max_pitch:.4g} rad",
                                   time=time, where="hull")
    if code == 2:
        raise ModelAssumptionError(
            f"hull bottom out of the water: waterline at {L - reach:.4g} m along the axis "
            f"(submerged length {L:.4g} m, pitch {phi:.4g} rad)", time=time, where="hull bottom")
    if code == 3:
        raise ModelAssumptionError(
            f"hull top under water: waterline reaches {L + reach:.4g} m along the axis, "
            f"hull length {p.length:.4g} m (pitch {phi:.4g} rad)", time=time, where="hull top")
