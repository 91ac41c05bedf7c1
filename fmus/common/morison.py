"""Morison's equation per unit length on a slender cylinder, for the tendon nodes and the hull strips.

f = CD rho D / 2 |Vr| Vr + CM rho pi D^2 / 4 a_n

with Vr the relative velocity normal to the member and a_n the fluid
acceleration normal to it. The added-mass reaction to the member's own
acceleration (-CA rho A v_tt) is not here: the callers keep it in their
mass, where an implicit integrator wants it.
"""
from __future__ import annotations

import numpy as np

__all__ = ["morison_normal"]


def morison_normal(u, w, du, dw, v_t, slope, diameter, rho, CD, CM):
    """Normal Morison force per length [N/m] on a member of given slope, and its derivative in v_t.

    Parameters
    ----------
    u, w : fluid velocity, horizontal and vertical [m/s]
    du, dw : fluid acceleration, horizontal and vertical [m/s2]
    v_t : lateral (horizontal) velocity of the member [m/s]
    slope : dv/dx of the member (0 for vertical) [-]
    diameter : outer diameter [m]; rho : water density [kg/m3]
    CD, CM : drag and inertia coefficients [-]

    Returns
    -------
    f : force per length in the horizontal (lateral) direction [N/m]
        (paper eq. 46-50: the normal component, to first order in the slope)
    dfdv : d f / d v_t [N s/m2], <= 0 (drag opposes the member's velocity)
    """
    c = 1.0 / np.sqrt(1.0 + slope * slope)
    vr = (u - v_t - w * slope) * c
    kd = 0.5 * CD * rho * diameter
    ki = CM * rho * np.pi * diameter**2 / 4.0
    f = kd * np.abs(vr) * vr + ki * (du - dw * slope) * c
    dfdv = -2.0 * kd * np.abs(vr) * c
    return f, dfdv
