"""Newmark / HHT-alpha time integration, one module for the hull, the tendon and the monolithic reference.

HHT-alpha (Hilber, Hughes and Taylor 1977) with ``alpha`` in [-1/3, 0]
takes Newmark's ``beta = (1 - alpha)^2 / 4`` and ``gamma = (1 - 2 alpha) / 2``:
second-order accurate, unconditionally stable, with numerical damping of
the high frequencies growing as ``alpha`` goes to -1/3; ``alpha = 0`` is the
trapezoidal rule (beta = 1/4, gamma = 1/2), which dissipates nothing. A step
of dt from (q, q', q'') predicts

    q_h  = q + dt q' + dt^2 (1/2 - beta) q''      q'_h = q' + dt (1 - gamma) q''

and corrects with the new accelerations a: ``q1 = q_h + beta dt^2 a``,
``q1' = q'_h + gamma dt a``; the residual is the equation of motion with
(1 + alpha) of the forces at the new time and alpha of the old.

Users: the hull's kernel (``fmus/hull/pitch_dynamics.py``, ``hinge_modes.py``)
and the monolithic reference (``orchestrator/reference/monolithic.py``) call
these; the beam tendon's kernel (``fmus/tendon/beam.py``) takes
``TRAPEZOIDAL`` and runs the update fused, node by node, into its banded
Newton loop, where a call per node would cost more than the update.
"""
from __future__ import annotations

from fmus.common.jit import kernel

__all__ = ["hht_coefficients", "newmark_predictor", "hermite", "TRAPEZOIDAL"]

TRAPEZOIDAL = (0.25, 0.5)   # (beta, gamma) of alpha = 0


@kernel
def hht_coefficients(alpha):
    """Newmark's (beta, gamma) for HHT-alpha ``alpha`` in [-1/3, 0]."""
    return (1 - alpha) ** 2 / 4, (1 - 2 * alpha) / 2


@kernel
def newmark_predictor(q, qd, a, dt, beta, gamma):
    """(q_h, q'_h): the parts of the new state known before the new accelerations (arrays)."""
    return q + dt * qd + dt * dt * (0.5 - beta) * a, qd + dt * (1 - gamma) * a


@kernel
def hermite(s, H, h):
    """Cubic Hermite basis on [0, 1] and its first two time derivatives (step H) into h (3 x 4):
    rows value, rate, accel; columns the weights of (x0, v0, x1, v1). The path a body's prescribed
    point follows over a step from its start state to a given end state (the hull's hinge, the
    tendon's top)."""
    h[0, 0] = 2 * s**3 - 3 * s**2 + 1
    h[0, 1] = (s**3 - 2 * s**2 + s) * H
    h[0, 2] = -2 * s**3 + 3 * s**2
    h[0, 3] = (s**3 - s**2) * H
    h[1, 0] = (6 * s**2 - 6 * s) / H
    h[1, 1] = 3 * s**2 - 4 * s + 1
    h[1, 2] = (-6 * s**2 + 6 * s) / H
    h[1, 3] = 3 * s**2 - 2 * s
    h[2, 0] = (12 * s - 6) / H**2
    h[2, 1] = (6 * s - 4) / H
    h[2, 2] = (-12 * s + 6) / H**2
    h[2, 3] = (6 * s - 2) / H
