"""Morison loads on strips of the submerged hull column (paper eq. 51-56), using the hull's own velocity.

The column from the hinge (axial coordinate zeta = 0) to the free surface
(zeta = L_HS) is cut into n equal strips. On each strip the force per
length normal to the axis is Morison's, from the fluid velocity relative
to the strip's own velocity and the fluid acceleration, both resolved
normal to the axis (``fmus.common.morison``); the axial (skin friction)
component is neglected, as in the paper. The strip forces give the
generalised forces on the hull's coordinates (hinge height X, hinge surge
Y, pitch phi): the force components and the moment about the hinge.
"""
from __future__ import annotations

import math
import numpy as np

from fmus.common.morison import morison_normal
from fmus.hull.properties import HullProperties
from fmus.tendon.interface import NodeKinematics

__all__ = ["StripKinematics", "strip_stations", "column_loads"]


class StripKinematics(NodeKinematics):
    """Fluid velocity [m/s] and acceleration [m/s2] at the strip centres: u, du horizontal, w, dw vertical
    (the same record as the tendon's nodes, with the same optional rates)."""


def strip_stations(n: int, submerged_length: float):
    """Axial coordinates of the strip centres [m] and the strip length [m]."""
    dz = max(submerged_length, 0.0) / n
    return (np.arange(n) + 0.5) * dz, dz


def strip_positions(q, n: int, submerged_length: float):
    """Heights above the sea floor and horizontal positions [m] of the strip centres."""
    zeta, _ = strip_stations(n, submerged_length)
    X, Y, phi = q
    return X + zeta * math.cos(phi), Y + zeta * math.sin(phi)


def column_loads(p: HullProperties, q, qdot, submerged_length: float, kin: StripKinematics):
    """Generalised Morison forces on (X, Y, phi) [N, N, N m] and their derivative in (X', Y', phi').

    Returns
    -------
    Q : array (3,): force along the vertical, the horizontal, and the moment about the hinge
    dQ_dqdot : array (3, 3): derivative of Q in the velocities (drag; negative semi-definite)
    """
    X, Y, phi = q
    n = kin.u.size
    zeta, dz = strip_stations(n, submerged_length)
    s, c = math.sin(phi), math.cos(phi)
    # normal direction of the axis in (X, Y), and per strip the map from (X', Y', phi') to normal velocity
    v_body = -s * qdot[0] + c * qdot[1] + zeta * qdot[2]
    # the normal velocity of the fluid, written as a lateral velocity on a member of zero slope
    un = -s * kin.w + c * kin.u
    an = -s * kin.dw + c * kin.du
    zero = np.zeros(n)
    cm = p.CM * (p.volume_factor if p.inertia_volume_scaling else 1.0)
    f, dfdv = morison_normal(un, zero, an, zero, v_body, 0.0, p.outer_diameter, p.water_density, p.CD, cm)
    F = f * dz
    Q = np.array([-s * F.sum(), c * F.sum(), float(F @ zeta)])
    nvec = np.stack([np.full(n, -s), np.full(n, c), zeta])       # (3, n)
    dQ = (nvec * (dfdv * dz)) @ nvec.T
    return Q, dQ
