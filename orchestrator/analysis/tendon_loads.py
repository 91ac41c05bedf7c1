"""Loads along the tendon from a run's records: the effective tension and the bending moment at every
node over time, their envelopes, and the outer-fibre stress for fatigue.

The tendon is the inextensible beam of ``fmus.tendon.beam``: its effective tension is the top
tension plus the net buoyancy of the length above, ``Te(s, t) = T_top(t) + q (l - s)``, with q the
net buoyancy per length (upward positive: the paper's tendon floats, so Te is least at the top and
most at the anchor). The bending moment is ``EI v_ss`` at the interior nodes, from the same second
differences as the beam's energy, and zero at the pinned ends. Nothing here runs a model: the inputs
are arrays, the tendon's properties numbers.
"""
from __future__ import annotations

import numpy as np

__all__ = ["effective_tension", "bending_moment", "envelopes", "fibre_stress"]


def effective_tension(top_tension, arc_length, length: float, q: float) -> np.ndarray:
    """Te [N] on (time, node) from the top tension [N] at each time and the nodes' arc length [m] from
    the anchor; ``length`` [m], ``q`` net buoyancy per length [N/m]."""
    return np.asarray(top_tension, float)[:, None] + q * (length - np.asarray(arc_length, float))[None, :]


def bending_moment(lateral, ds: float, EI: float) -> np.ndarray:
    """M = EI v_ss [N m] on (time, node) from the lateral displacement [m] of nodes 1..N (node 0, the
    anchor, at zero), equally spaced by ``ds`` [m]; zero at the pinned top."""
    v = np.asarray(lateral, float)
    full = np.concatenate([np.zeros((v.shape[0], 1)), v], axis=1)
    M = np.zeros_like(v)
    M[:, :-1] = EI * (full[:, 2:] - 2 * full[:, 1:-1] + full[:, :-2]) / ds ** 2
    return M


def envelopes(field) -> dict:
    """Least, largest and standard deviation over time (axis 0) at each node."""
    f = np.asarray(field, float)
    return {"min": f.min(axis=0), "max": f.max(axis=0), "std": f.std(axis=0)}


def fibre_stress(Te, M, area: float, inertia: float, radius: float) -> np.ndarray:
    """The larger-magnitude outer-fibre stress [Pa]: axial ``Te / A`` plus the bending ``|M| r / I`` on
    the tension side (the fibre whose stress range fatigue counts)."""
    return np.asarray(Te, float) / area + np.abs(np.asarray(M, float)) * radius / inertia
