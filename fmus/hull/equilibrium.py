"""Static pitch equilibria of the hull about a fixed hinge (paper section 8.1.3).

Moment about the hinge in still water, positive toward +phi:

    m(phi) = M g a sin phi - rho g V_HS(phi) l_b(phi)

Upright (phi = 0) is always an equilibrium; it is stable when the pitch
stiffness

    k_phi = -m'(0) = F_b (DH^2 / (16 L_HS) + L_HS / 2) - M g a

is positive. When it is not (Case 2 with the paper's volume factor: the
buoyant tendon pulls the hinge up, the hull is too heavy for its reduced
buoyancy), the hull tips until the growing submerged volume (L_HS =
(d - X)/cos phi) and arm restore the balance: a tilted equilibrium +-phi*.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from fmus.hull.hydrostatics import hydrostatics
from fmus.hull.properties import HullProperties

__all__ = ["pitch_stiffness", "static_moment", "pitch_equilibria", "Equilibrium", "stable_equilibrium"]


def pitch_stiffness(p: HullProperties, hinge_height: float, eta: float = 0.0) -> float:
    """k_phi [N m/rad] of the upright hull about a fixed hinge."""
    hs = hydrostatics(p, hinge_height, 0.0, eta)
    L = hs.submerged_length
    return hs.buoyancy * (p.outer_diameter**2 / (16.0 * L) + 0.5 * L) - p.mass * p.g * p.cm_height


def static_moment(p: HullProperties, hinge_height: float, phi: float, eta: float = 0.0) -> float:
    """Moment [N m] of gravity and buoyancy about the hinge, positive toward +phi."""
    hs = hydrostatics(p, hinge_height, phi, eta)
    return p.mass * p.g * p.cm_height * math.sin(phi) + hs.moment


@dataclass(frozen=True)
class Equilibrium:
    pitch: float          # [rad]
    stable: bool
    tension: float        # vertical force on the tendon top, F_b - M g [N]
    stiffness: float      # -dm/dphi [N m/rad]


def pitch_equilibria(p: HullProperties, hinge_height: float, eta: float = 0.0, n_scan: int = 2001):
    """All static pitch equilibria in [0, max_pitch) (the problem is symmetric in phi), ascending."""
    phis = np.linspace(0.0, p.max_pitch * (1 - 1e-9), n_scan)
    m = np.array([static_moment(p, hinge_height, f, eta) for f in phis])
    roots = [0.0]
    for i in range(1, n_scan - 1):
        if m[i] == 0.0 or m[i] * m[i + 1] < 0:
            roots.append(brentq(lambda f: static_moment(p, hinge_height, f, eta), phis[i], phis[i + 1],
                                xtol=1e-15, rtol=1e-15))
    out = []
    for r in roots:
        h = 1e-7
        k = -(static_moment(p, hinge_height, r + h, eta) - static_moment(p, hinge_height, r - h, eta)) / (2 * h)
        hs = hydrostatics(p, hinge_height, r, eta)
        out.append(Equilibrium(r, k > 0, hs.buoyancy - p.mass * p.g, k))
    return out


def stable_equilibrium(p: HullProperties, hinge_height: float, eta: float = 0.0) -> Equilibrium:
    """The stable equilibrium nearest upright (phi >= 0); raises if there is none below max_pitch."""
    for e in pitch_equilibria(p, hinge_height, eta):
        if e.stable:
            return e
    raise ValueError(f"no stable pitch equilibrium below max_pitch = {p.max_pitch:g} rad "
                     f"(hinge at {hinge_height:g} m, mass {p.mass:g} kg, volume_factor {p.volume_factor:g})")
