"""Morison loads on strips of the submerged hull column (paper eq. 51-56), using the hull's own velocity.

The wet column, from the hinge (axial coordinate zeta = 0) to the free
surface (zeta = L_HS, or the top when it is under water), is cut into n
strips at the points and weights of an n-point Gauss-Legendre rule
(``strip_rule``; ``midpoint``, n equal strips, is kept for the recorded
references): the load integral is smooth along the column (the waves'
kinematics decay as exp(k z)), so 10 Gauss points are within 1e-4 of the
converged wave-frequency response where 10 equal strips were 1-3 % low at
periods of 5-7 s (docs/hull.md). On each strip the force per
length normal to the axis is Morison's, from the fluid velocity relative
to the strip's own velocity and the fluid acceleration, both resolved
normal to the axis (``fmus.common.morison``); the axial (skin friction)
component is neglected, as in the paper. The strip forces give the
generalised forces on the hull's coordinates (hinge height X, hinge surge
Y, pitch phi): the force components and the moment about the hinge.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from fmus.common.jit import kernel
from fmus.common.morison import morison_constants as _morison_constants, morison_point
from fmus.hull.properties import HullProperties
from fmus.common.fluid_kinematics import FluidKinematics

__all__ = ["StripKinematics", "STRIP_RULES", "strip_rule", "strip_positions", "strip_centres", "column_loads",
           "column_loads_kernel", "morison_constants"]


class StripKinematics(FluidKinematics):
    """Fluid velocity [m/s] and acceleration [m/s2] at the strip centres: u, du horizontal, w, dw vertical
    (the same record as the tendon's nodes, with the same optional rates)."""


STRIP_RULES = ("gauss", "midpoint")


@functools.lru_cache(maxsize=32)
def strip_rule(n: int, rule: str = "gauss"):
    """(points, weights) of the strips as fractions of the wet length: Gauss-Legendre on [0, 1], or n
    equal strips (``midpoint``); the weights sum to 1. Read-only arrays."""
    if rule == "midpoint":
        x, w = (np.arange(n) + 0.5) / n, np.full(n, 1.0 / n)
    elif rule == "gauss":
        x, w = np.polynomial.legendre.leggauss(n)
        x, w = 0.5 * (x + 1.0), 0.5 * w
    else:
        raise ValueError(f"strip rule {rule!r}: choose one of {', '.join(STRIP_RULES)}")
    x.flags.writeable = w.flags.writeable = False
    return x, w


@kernel
def strip_centres(X, Y, phi, submerged_length, sx, sy, xs):
    """Heights above the sea floor and horizontal positions [m] of the strip points into sx, sy (xs: the
    points as fractions of the wet length)."""
    n = sx.size
    L = max(submerged_length, 0.0)
    c, s = math.cos(phi), math.sin(phi)
    for i in range(n):
        zeta = xs[i] * L
        sx[i] = X + zeta * c
        sy[i] = Y + zeta * s


def strip_positions(q, n: int, submerged_length: float, length: float = math.inf, rule: str = "gauss"):
    """Heights above the sea floor and horizontal positions [m] of the strip points on the wet part
    of the axis, up to ``submerged_length`` L_HS [m] or the hull's ``length`` [m] if the top is under."""
    sx, sy = np.empty(n), np.empty(n)
    strip_centres(float(q[0]), float(q[1]), float(q[2]), min(float(submerged_length), float(length)), sx, sy,
                  strip_rule(n, rule)[0])
    return sx, sy


@kernel
def column_loads_kernel(kd, ki, phi, qdot, L, dL_dX, dL_dphi, u, w, du, dw, Q, C, K, xs, ws):
    """Morison strips of the column (``column_loads``), compiled, with the tangent.

    ``kd`` = CD rho D / 2 [kg/m2], ``ki`` = CM_eff rho pi D^2 / 4 [kg/m]. Writes into ``Q`` (3) the
    generalised forces, into ``C`` (3 x 3) their derivative in (X', Y', phi') and into ``K`` (3 x 3)
    their derivative in (X, Y, phi) (through the pitch and the submerged length L(X, phi); the fluid
    kinematics are given). The strip forces enter Q with the column's normal n_i = (-sin, cos, zeta_i).
    ``xs``, ``ws``: the strips' points and weights as fractions of the wet length L [m].
    """
    n = u.size
    s = math.sin(phi)
    c = math.cos(phi)
    Lp = L if L > 0.0 else 0.0
    on = 1.0 if L > 0.0 else 0.0
    for i in range(3):
        Q[i] = 0.0
        for j in range(3):
            C[i, j] = 0.0
            K[i, j] = 0.0
    S = 0.0
    Z = 0.0
    dS_dX = 0.0
    dS_dphi = 0.0
    dZ_dX = 0.0
    dZ_dphi = 0.0
    for i in range(n):
        ci = xs[i]
        zeta = ci * Lp
        dz = ws[i] * Lp
        v_body = -s * qdot[0] + c * qdot[1] + zeta * qdot[2]
        un = -s * w[i] + c * u[i]
        an = -s * dw[i] + c * du[i]
        f, dfdv, vr = morison_point(un, 0.0, an, 0.0, v_body, 0.0, kd, ki)
        avr = abs(vr)
        F = f * dz
        S += F
        Z += F * zeta
        # C = sum n_i n_i^T dfdv dz
        g = dfdv * dz
        n0, n1, n2 = -s, c, zeta
        C[0, 0] += n0 * n0 * g
        C[0, 1] += n0 * n1 * g
        C[0, 2] += n0 * n2 * g
        C[1, 1] += n1 * n1 * g
        C[1, 2] += n1 * n2 * g
        C[2, 2] += n2 * n2 * g
        # d F_i / d phi at fixed L, and d F_i / d L (zeta_i = ci L, dz = L / n)
        dvr_dphi = (-c * w[i] - s * u[i]) - (-c * qdot[0] - s * qdot[1])
        dvr_dL = -ci * qdot[2] * on
        dF_dphi_L = (2.0 * kd * avr * dvr_dphi + ki * (-c * dw[i] - s * du[i])) * dz
        dF_dL = 2.0 * kd * avr * dvr_dL * dz + f * on * ws[i]
        dF_dX = dF_dL * dL_dX
        dF_dphi = dF_dphi_L + dF_dL * dL_dphi
        dS_dX += dF_dX
        dS_dphi += dF_dphi
        dZ_dX += dF_dX * zeta + F * ci * on * dL_dX
        dZ_dphi += dF_dphi * zeta + F * ci * on * dL_dphi
    C[1, 0] = C[0, 1]
    C[2, 0] = C[0, 2]
    C[2, 1] = C[1, 2]
    Q[0] = -s * S
    Q[1] = c * S
    Q[2] = Z
    # K = dQ/dq here (the caller negates); no dependence on Y
    K[0, 0] = -s * dS_dX
    K[0, 2] = -c * S - s * dS_dphi
    K[1, 0] = c * dS_dX
    K[1, 2] = -s * S + c * dS_dphi
    K[2, 0] = dZ_dX
    K[2, 2] = dZ_dphi


def morison_constants(p: HullProperties):
    """(kd, ki) of the column: CD rho D / 2 [kg/m2] and the inertia CM rho pi D^2 / 4 [kg/m] on the
    full section (times the volume factor with ``added_mass = "scaled"``)."""
    return _morison_constants(p.outer_diameter, p.water_density, p.CD, p.CM * p.inertia_scale)


def column_loads(p: HullProperties, q, qdot, submerged_length: float, kin: StripKinematics):
    """Generalised Morison forces on (X, Y, phi) [N, N, N m] and their derivative in (X', Y', phi').

    Returns
    -------
    Q : array (3,): force along the vertical, the horizontal, and the moment about the hinge
    dQ_dqdot : array (3, 3): derivative of Q in the velocities (drag; negative semi-definite)
    """
    kd, ki = morison_constants(p)
    Q, C, K = np.empty(3), np.empty((3, 3)), np.empty((3, 3))
    f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    xs, ws = strip_rule(np.size(kin.u), p.strip_rule)
    column_loads_kernel(kd, ki, float(q[2]), f(qdot), min(float(submerged_length), p.length), 0.0, 0.0,
                        f(kin.u), f(kin.w), f(kin.du), f(kin.dw), Q, C, K, xs, ws)
    return Q, C
