"""Natural frequencies and mode shapes of the coupled TLP, linearised about its static equilibrium.

Beam tendon: the monolithic model's residual ``R(z, z', z'')`` (unknowns: the
tendon's lateral node displacements v and the hull's pitch phi, the hinge
eliminated, the hull's inertia in the tendon's top boundary condition) is
differentiated at rest, in still water, at the static equilibrium
(v = 0, phi = phi_eq): ``M = dR/dz''`` (exact: R is linear in z''),
``K = dR/dz`` by central differences. The tangent stiffness so obtained holds
the tension's geometric stiffness, the bending stiffness, the hydrostatic
pitch stiffness and the hinge's coupling; the masses hold the added masses
(``CM - 1``) of tendon and column. Quadratic drag has no linear part about
rest, so the linearised system is undamped: its frequencies are those of the
lightly damped free vibrations to first order in the damping ratio.

Massless spring: the hull on a straight inextensible (or elastic, ``EA > 0``)
link, unknowns (Y, phi) (and X when ``EA > 0``); the link adds the lateral
stiffness ``T / L`` of a taut string and the axial ``EA / L``.

``K phi = omega^2 M phi`` is solved with scipy.linalg.eig (the hydrostatic
terms make K slightly unsymmetric in a tilted equilibrium).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from fmus.hull.column_loads import StripKinematics
from fmus.hull.equilibrium import stable_equilibrium
from fmus.hull.hydrostatics import hydrostatics
from fmus.hull.pitch_dynamics import RigidHull
from fmus.common.fluid_kinematics import NodeKinematics

__all__ = ["Mode", "ModalAnalysis", "natural_modes"]


@dataclass
class Mode:
    """One natural mode. ``shape`` is the tendon's lateral displacement at ``heights`` [m above the
    anchor] (the top last), scaled to a largest |value| of 1; ``pitch`` the hull's pitch [rad] with that
    scaling. ``surge_participation`` and ``pitch_participation`` are the mode's share of the static
    response of hull surge to a lateral force at the hinge, and of pitch to a pitch moment."""
    frequency_hz: float
    shape: np.ndarray
    pitch: float
    top_surge: float
    tendon_nodes_crossings: int
    surge_participation: float
    pitch_participation: float

    @property
    def label(self) -> str:
        if self.surge_participation >= 0.3 and self.surge_participation >= self.pitch_participation:
            return "surge"
        if self.pitch_participation >= 0.3:
            return "pitch"
        return f"tendon {self.tendon_nodes_crossings + 1}"

    def as_dict(self) -> dict:
        return {"frequency_hz": self.frequency_hz, "label": self.label, "top_surge": self.top_surge,
                "pitch_rad": self.pitch, "tendon_zero_crossings": self.tendon_nodes_crossings,
                "surge_participation": self.surge_participation, "pitch_participation": self.pitch_participation}


@dataclass
class ModalAnalysis:
    """The modes of one preset, ascending in frequency, and the equilibrium they are taken about."""
    tendon_model: str
    equilibrium_pitch_rad: float
    equilibrium_tension_N: float
    heights: np.ndarray
    modes: list[Mode] = field(default_factory=list)

    def dominant(self, kind: str) -> Mode:
        """The mode with the largest participation in ``kind`` ("surge" or "pitch")."""
        key = {"surge": lambda m: m.surge_participation, "pitch": lambda m: m.pitch_participation}[kind]
        return max(self.modes, key=key)

    def as_dict(self) -> dict:
        return {"tendon_model": self.tendon_model, "equilibrium_pitch_rad": self.equilibrium_pitch_rad,
                "equilibrium_tension_N": self.equilibrium_tension_N,
                "dominant_surge_hz": self.dominant("surge").frequency_hz,
                "dominant_pitch_hz": self.dominant("pitch").frequency_hz,
                "modes": [m.as_dict() for m in self.modes]}


def _solve(M, K, lateral, top_index, pitch_index, heights, n_modes, model, eq):
    w2, vecs = scipy.linalg.eig(K, M)
    w2 = np.real(w2)
    vecs = np.real(vecs)
    keep = np.isfinite(w2) & (w2 > 0)
    order = np.argsort(w2[keep])
    w2, vecs = w2[keep][order], vecs[:, keep][:, order]
    # static responses to a unit lateral force at the hinge and a unit pitch moment, as modal sums
    # x = sum_i phi_i (phi_i^T F) / (w_i^2 m_i); participation = the mode's term over the total
    modal_mass = np.einsum("ij,ij->j", vecs, M @ vecs)
    surge_terms = vecs[top_index] ** 2 / (w2 * modal_mass)
    pitch_terms = vecs[pitch_index] ** 2 / (w2 * modal_mass)
    surge_terms /= surge_terms.sum()
    pitch_terms /= pitch_terms.sum()
    out = ModalAnalysis(model, eq.pitch, eq.tension, heights)
    for i in range(min(n_modes, w2.size)):
        v = vecs[lateral, i]
        # scaled by the largest lateral displacement; a mode without one (pure pitch) by its pitch
        scale = np.max(np.abs(v)) if np.max(np.abs(v)) > 1e-9 * np.max(np.abs(vecs[:, i])) else abs(vecs[pitch_index, i])
        v = v / scale
        sign = 1.0 if v[np.argmax(np.abs(v))] >= 0 else -1.0
        v = sign * v
        crossings = int(np.count_nonzero(np.diff(np.sign(v[np.abs(v) > 1e-6])) != 0))
        out.modes.append(Mode(frequency_hz=math.sqrt(w2[i]) / (2 * math.pi), shape=v,
                              pitch=float(sign * vecs[pitch_index, i] / scale),
                              top_surge=float(v[-1]),
                              tendon_nodes_crossings=crossings,
                              surge_participation=float(surge_terms[i]),
                              pitch_participation=float(pitch_terms[i])))
    return out


def _beam_modes(sc, n_modes: int) -> ModalAnalysis:
    from orchestrator.reference.monolithic import MonolithicTLP
    calm = sc.with_overrides({"run": {"forcing": "none", "initial_offset": 0.0}, "waves": {"Hs": 0.0}})
    m = MonolithicTLP.from_scenario(calm)
    N = m.N
    node, strip, eta = NodeKinematics.still(N), StripKinematics.still(m.hull.props.n_strips), 0.0
    z0 = np.concatenate([np.zeros(N), [m.phi]])
    zero = np.zeros(N + 1)

    def R(z, zdd):
        return m.residual(z, zero, zdd, node, strip, eta)[0]

    R0 = R(z0, zero)
    M = np.empty((N + 1, N + 1))
    K = np.empty((N + 1, N + 1))
    for j in range(N + 1):
        e = np.zeros(N + 1)
        e[j] = 1.0
        M[:, j] = R(z0, e) - R0
        h = 1e-6 if j == N else 1e-4
        K[:, j] = (R(z0 + h * e, zero) - R(z0 - h * e, zero)) / (2 * h)
    eq = stable_equilibrium(m.hull.props, m.l)
    return _solve(M, K, np.arange(N), N - 1, N, m.beam.node_heights(), n_modes, "beam", eq)


def _spring_modes(sc, n_modes: int) -> ModalAnalysis:
    tp = sc.beam_properties()
    hp = sc.hull_properties()
    EA = float(sc["tendon"]["EA"])
    eq = stable_equilibrium(hp, tp.length)
    L = tp.length * (1 + eq.tension / EA) if EA > 0 else tp.length
    hull = RigidHull(hp, L, 0.0, eq.pitch, hinge="free")
    q0 = np.array([L, 0.0, eq.pitch])
    still = StripKinematics.still(hp.n_strips)
    Mh = hull.mass_matrix(q0, hydrostatics(hp, q0[0], q0[2], 0.0).submerged_length)
    Kh = np.empty((3, 3))
    for j, h in enumerate((1e-4, 1e-4, 1e-6)):
        e = np.zeros(3)
        e[j] = h
        Kh[:, j] = -(hull.forces(q0 + e, np.zeros(3), 0.0, still)[0]
                     - hull.forces(q0 - e, np.zeros(3), 0.0, still)[0]) / (2 * h)
    Kh[1, 1] += eq.tension / L
    dofs = [0, 1, 2] if EA > 0 else [1, 2]
    if EA > 0:
        Kh[0, 0] += EA / tp.length
    M, K = Mh[np.ix_(dofs, dofs)], Kh[np.ix_(dofs, dofs)]
    top = dofs.index(1)
    # the straight link's lateral displacement is linear in height: reported at the beam's node heights
    heights = tp.length / tp.n_segments * np.arange(1, tp.n_segments + 1)
    res = _solve(M, K, np.array([top]), top, dofs.index(2), heights, n_modes, "spring", eq)
    for mode in res.modes:
        mode.shape = mode.top_surge * heights / heights[-1]
        mode.tendon_nodes_crossings = 0
    return res


def natural_modes(sc, n_modes: int = 8) -> ModalAnalysis:
    """Natural modes of scenario ``sc`` (its hull, tendon and tendon model) about its static equilibrium."""
    if n_modes < 1:
        raise ValueError(f"n_modes = {n_modes}: must be >= 1")
    if sc["tendon"]["model"] == "spring":
        return _spring_modes(sc, n_modes)
    return _beam_modes(sc, n_modes)
