"""Morison's equation per unit length on a slender cylinder, for the tendon nodes and the hull strips.

f = CD rho D / 2 |Vr| Vr + CM rho pi D^2 / 4 a_n

with Vr the relative velocity normal to the member and a_n the fluid
acceleration normal to it. The added-mass reaction to the member's own
acceleration (-CA rho A v_tt) is not here: the callers keep it in their
mass, where an implicit integrator wants it.
"""
from __future__ import annotations

import math

import numpy as np

from fmus.common.jit import kernel

__all__ = ["morison_normal", "morison_point", "morison_constants"]


def morison_constants(diameter, rho, CD, CM):
    """(kd, ki): the drag factor CD rho D / 2 [kg/m2] and the inertia factor CM rho pi D^2 / 4 [kg/m]."""
    return 0.5 * CD * rho * diameter, CM * rho * math.pi * diameter**2 / 4.0


@kernel
def morison_point(u, w, du, dw, v_t, slope, kd, ki):
    """Normal Morison force per length [N/m] at one point, its derivative in v_t [N s/m2] and the
    relative normal velocity [m/s] (``morison_normal`` for the arguments; kd, ki from
    ``morison_constants``)."""
    c = 1.0 / math.sqrt(1.0 + slope * slope)
    vr = (u - v_t - w * slope) * c
    avr = abs(vr)
    return kd * avr * vr + ki * (du - dw * slope) * c, -2.0 * kd * avr * c, vr


@kernel
def _morison_arrays(u, w, du, dw, v_t, slope, kd, ki, f, dfdv):
    for i in range(u.size):
        f[i], dfdv[i], _ = morison_point(u[i], w[i], du[i], dw[i], v_t[i], slope[i], kd, ki)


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
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (u, w, du, dw, v_t, slope)))
    shape = arrays[0].shape
    flat = [np.ascontiguousarray(a).ravel() for a in arrays]
    kd, ki = morison_constants(diameter, rho, CD, CM)
    f, dfdv = np.empty(flat[0].size), np.empty(flat[0].size)
    _morison_arrays(*flat, kd, ki, f, dfdv)
    return f.reshape(shape), dfdv.reshape(shape)
