"""Buoyancy of the tilted cylinder cut by a plane waterline (paper eq. 26, 33-34), exact in every position.

The cylinder (radius R, length H) is pinned at its bottom end at height X;
its axis leans by phi from the vertical. The axis meets the surface
(height d + eta) at the axial coordinate L_HS = (d + eta - X) / cos phi. A
point of the cylinder at axial coordinate zeta and at s across the axis in
the plane of the motion (s > 0 on the low side when phi > 0) is wet when

    zeta < L_HS + s tan phi.

Cut the cylinder into chords parallel to the axis, of width
w(s) = 2 sqrt(R^2 - s^2): the chord at s is wet over
f(s) = clip(L_HS + s tan phi, 0, H) of its length, and

    V   = int w f ds,     S_a = int w f^2 / 2 ds,     S_t = int w s f ds

are the wet volume and its first moments along and across the axis, each
a sum of the closed-form integrals of w, w s and w s^2 over the chords that
are dry, cut by the waterline, or wholly wet. That one formula holds with
the bottom face wet and the top dry (f linear on every chord: V = pi R^2
L_HS and the paper's arm), with the waterline across the top face or the
bottom face, wholly submerged (V = pi R^2 H, the cap) and wholly dry
(V = 0); V, S_a and S_t are continuous across each crossing. The centre of
buoyancy lies at zeta_b = S_a / V along the axis and xi_b = S_t / V across
it, its horizontal distance from the hinge is

    l_b = zeta_b sin phi + xi_b cos phi,

which with both faces clear of the surface is the paper's

    l_b = ( DH^2 / (32 L_HS) (2 + tan^2 phi) + L_HS / 2 ) sin phi.

The volume factor f_V of the paper's section 6 scales the volume (and so
the buoyancy) but not the arm. The buoyancy force and its moment derive
from one potential (the displaced water's), so their tangent is symmetric:
d Fb / d phi = d M_b / d X (tested).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from fmus.common.checks import ModelAssumptionError
from fmus.common.jit import kernel
from fmus.hull.properties import HullProperties

__all__ = ["Hydrostatics", "hydrostatics", "buoyancy", "wet_volume", "wet_length", "face_flags",
           "check_submergence", "check_submergence_length", "submergence_code", "TOP_WET", "BOTTOM_DRY"]

TOP_WET, BOTTOM_DRY = 1, 2
"""Bits of :func:`face_flags`: the waterline crosses (or lies above) the top face; it crosses (or lies
below) the bottom face."""


@dataclass(frozen=True)
class Hydrostatics:
    submerged_length: float  # L_HS [m]: where the axis meets the surface (beyond the hull's length when it is under)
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
def _chord_integrals(R, a, b):
    """(int w, int w s, int w s^2) over a <= s <= b (both in [-R, R]), w = 2 sqrt(R^2 - s^2) [m2, m3, m4]."""
    ua = min(1.0, max(-1.0, a / R))
    ub = min(1.0, max(-1.0, b / R))
    ra = math.sqrt(max(0.0, 1.0 - ua * ua))
    rb = math.sqrt(max(0.0, 1.0 - ub * ub))
    sa, sb = math.asin(ua), math.asin(ub)
    R2 = R * R
    j0 = R2 * ((ub * rb + sb) - (ua * ra + sa))
    j1 = -2.0 / 3.0 * R2 * R * (rb * rb * rb - ra * ra * ra)
    j2 = R2 * R2 * ((0.25 * sb - 0.25 * ub * (1.0 - 2.0 * ub * ub) * rb)
                    - (0.25 * sa - 0.25 * ua * (1.0 - 2.0 * ua * ua) * ra))
    return j0, j1, j2


@kernel
def wet_volume(radius, length, L, t):
    """The wet part of the cylinder (radius, length [m]) whose axis meets the waterline at L [m] and
    leans by t = tan(phi): (V, S_a, S_t) [m3, m4, m4] of the module docstring, with their derivatives
    (dV/dL, dV/dt, dSa/dL, dSa/dt, dSt/dL, dSt/dt)."""
    R, H = radius, length
    sig = 1.0 if t >= 0.0 else -1.0
    ta = abs(t)
    # chords with s < a are dry, a < s < b cut by the waterline, s > b wholly wet (in s' = sig s)
    if ta > 0.0:
        a = min(R, max(-R, -L / ta))
        b = min(R, max(-R, (H - L) / ta))
    elif L <= 0.0:
        a = b = R
    elif L >= H:
        a = b = -R
    else:
        a, b = -R, R
    l0, l1, l2 = _chord_integrals(R, a, b)
    f0, f1, _ = _chord_integrals(R, b, R)
    V = L * l0 + ta * l1 + H * f0
    Sa = 0.5 * (L * L * l0 + 2.0 * L * ta * l1 + ta * ta * l2) + 0.5 * H * H * f0
    St = sig * (L * l1 + ta * l2 + H * f1)
    # Leibniz: f is continuous where the pieces meet, so only the cut chords vary
    return (V, Sa, St, l0, sig * l1, L * l0 + ta * l1, sig * (L * l1 + ta * l2), sig * l1, l2)


@kernel
def buoyancy(depth, eta, rho_g_fv_area, radius, length, hinge_height, phi):
    """Submerged length L_HS [m] (where the axis meets the surface), volume-scaled buoyancy [N],
    moment arm l_b [m] and the centre of buoyancy (zeta_b, xi_b) [m] of the wet part, with the
    derivatives of (L_HS, buoyancy, buoyancy moment) in the hinge height X and the pitch phi: the
    formulas of the module docstring, and their tangent.

    Returns (L, Fb, arm, zeta_b, xi_b, dL_dX, dL_dphi, dFb_dX, dFb_dphi, dMom_dX, dMom_dphi),
    the moment being -Fb l_b [N m] (positive in +phi).
    """
    c = math.cos(phi)
    s = math.sin(phi)
    t = math.tan(phi)
    L = (depth + eta - hinge_height) / c
    dL_dX = -1.0 / c
    dL_dphi = L * t
    dt_dphi = 1.0 + t * t
    V, Sa, St, dV_dL, dV_dt, dSa_dL, dSa_dt, dSt_dL, dSt_dt = wet_volume(radius, length, L, t)
    K = rho_g_fv_area / (math.pi * radius * radius)     # rho g f_V [N/m3]
    Fb = K * V
    if V > 0.0:
        zeta = Sa / V
        xi = St / V
        arm = zeta * s + xi * c
    else:
        zeta = xi = arm = 0.0
    dFb_dX = K * dV_dL * dL_dX
    dFb_dphi = K * (dV_dL * dL_dphi + dV_dt * dt_dphi)
    # moment = -K (S_a sin phi + S_t cos phi)
    dM_dX = -K * (dSa_dL * s + dSt_dL * c) * dL_dX
    dM_dphi = -K * ((dSa_dL * dL_dphi + dSa_dt * dt_dphi) * s + Sa * c
                    + (dSt_dL * dL_dphi + dSt_dt * dt_dphi) * c - St * s)
    return L, Fb, arm, zeta, xi, dL_dX, dL_dphi, dFb_dX, dFb_dphi, dM_dX, dM_dphi


@kernel
def wet_length(length, L):
    """The wet part of the axis [m], clip(L_HS, 0, length), and its derivative in L_HS (0 or 1): where
    the hull's Morison strips and its added mass lie."""
    if L <= 0.0:
        return 0.0, 0.0
    if L >= length:
        return length, 0.0
    return L, 1.0


@kernel
def face_flags(radius, length, L, phi):
    """TOP_WET when the waterline crosses the top face or lies above it, plus BOTTOM_DRY when it
    crosses the bottom face or lies below it (0: the paper's range, bottom wet and top dry)."""
    reach = radius * abs(math.tan(phi))
    flags = 0
    if not L + reach < length:
        flags += TOP_WET
    if not L - reach > 0.0:
        flags += BOTTOM_DRY
    return flags


def hydrostatics(p: HullProperties, hinge_height: float, phi: float, eta: float = 0.0) -> Hydrostatics:
    """Buoyancy of the hull with its hinge at ``hinge_height`` [m], pitch ``phi`` [rad], surface ``eta`` [m]."""
    L, Fb, arm, zeta, xi = buoyancy(p.water_depth, float(eta), p.water_density * p.g * p.volume_factor
                                    * p.section_area, p.radius, p.length, float(hinge_height),
                                    float(phi))[:5]
    return Hydrostatics(L, Fb / (p.water_density * p.g), Fb, arm, zeta, xi)


def waterline_surge(water_depth: float, hinge_height: float, hinge_surge: float, phi: float) -> float:
    """The horizontal position [m] where the hull's axis crosses the mean water level: where the hull
    takes the surface elevation its buoyancy and submergence use (the paper's eq. 33 takes eta at
    the hull; linear wave theory evaluates it at the mean level)."""
    return float(hinge_surge + (water_depth - hinge_height) * math.tan(phi))


def check_submergence(p: HullProperties, hs: Hydrostatics, phi: float, time: float | None = None):
    """Stop when the hull leaves the model's range: pitch beyond ``max_pitch``, and with
    ``stop_on_submergence`` a top face reached by the water or a bottom face out of it."""
    check_submergence_length(p, hs.submerged_length, phi, time)


@kernel
def submergence_code(radius, length, max_pitch, submerged_length, phi, strict):
    """0 where the hull may go on; 1 for |pitch| above max_pitch; with ``strict`` (stop_on_submergence)
    also 2 for the bottom face out of the water, 3 for the top face under it
    (``check_submergence_length`` gives the message)."""
    if not abs(phi) <= max_pitch:
        return 1
    if not strict:
        return 0
    flags = face_flags(radius, length, submerged_length, phi)
    if flags & BOTTOM_DRY:
        return 2
    if flags & TOP_WET:
        return 3
    return 0


def check_submergence_length(p: HullProperties, submerged_length: float, phi: float, time: float | None = None):
    """``check_submergence`` for a submerged length L_HS [m] along the axis."""
    code = submergence_code(p.radius, p.length, p.max_pitch, float(submerged_length), float(phi),
                            p.stop_on_submergence)
    if code == 0:
        return
    reach = p.radius * abs(math.tan(phi))
    L = submerged_length
    if code == 1:
        raise ModelAssumptionError(f"hull pitch {phi:.4g} rad exceeds max_pitch = {p.max_pitch:.4g} rad",
                                   time=time, where="hull")
    hint = " (hull.stop_on_submergence = true; false lets the faces cross the surface)"
    if code == 2:
        raise ModelAssumptionError(
            f"hull bottom out of the water: waterline at {L - reach:.4g} m along the axis "
            f"(submerged length {L:.4g} m, pitch {phi:.4g} rad){hint}", time=time, where="hull bottom")
    raise ModelAssumptionError(
        f"hull top under water: waterline reaches {L + reach:.4g} m along the axis, "
        f"hull length {p.length:.4g} m (pitch {phi:.4g} rad){hint}", time=time, where="hull top")
