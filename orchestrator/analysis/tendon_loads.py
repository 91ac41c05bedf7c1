"""Loads along the tendon from a run's records: the effective tension and the bending moment at every
node over time, their envelopes, and the stress of the section's extreme fibres for fatigue.

The tendon is the inextensible beam of ``fmus.tendon.beam``: its effective tension is the top
tension plus the net buoyancy of the length above, ``Te(s, t) = T_top(t) + q (l - s)``, with q the
net buoyancy per length (upward positive: the paper's tendon floats, so Te is least at the top and
most at the anchor). The bending moment is ``EI v_ss`` at the interior nodes, from the same second
differences as the beam's energy, and zero at the pinned ends. Nothing here runs a model: the inputs
are arrays, the tendon's properties numbers.
"""
from __future__ import annotations

import numpy as np

__all__ = ["effective_tension", "bending_moment", "envelopes", "fibre_stress", "fibre_damage", "FIBRES"]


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


FIBRES = (1.0, -1.0)
"""The section's fibres whose stress fatigue counts: the two extreme fibres in the plane of bending,
at +y (the side a positive bending moment stretches) and at -y."""


def fibre_stress(Te, M, area: float, inertia: float, radius: float, side: float = 1.0) -> np.ndarray:
    """The stress [Pa] of the extreme fibre on ``side`` (+1 or -1, ``FIBRES``) of the plane of bending:
    axial ``Te / A`` plus ``side M r / I``. A bending cycle from -M to +M is one cycle of range
    2 M r / I at each fibre (an absolute value of M would fold it into two of half the range)."""
    return np.asarray(Te, float) / area + side * np.asarray(M, float) * radius / inertia


def fibre_damage(Te, M, area: float, inertia: float, radius: float, duration_s: float, curve=None) -> dict:
    """Miner's damage of each fibre (``FIBRES``) over a history of effective tension ``Te`` [N] and
    bending moment ``M`` [N m] lasting ``duration_s``: ``per_fibre`` (one ``miner_damage`` result per
    fibre), the ``worst`` fibre's index and its side, and its ``damage`` and ``damage_per_year``."""
    from orchestrator.analysis.fatigue import DNV_D_SEAWATER_CP, miner_damage
    curve = curve or DNV_D_SEAWATER_CP
    per = [miner_damage(fibre_stress(Te, M, area, inertia, radius, side), duration_s, curve) for side in FIBRES]
    worst = max(range(len(FIBRES)), key=lambda i: per[i]["damage"])
    return {"per_fibre": per, "worst": worst, "worst_side": FIBRES[worst], "damage": per[worst]["damage"],
            "damage_per_year": per[worst]["damage_per_year"]}
