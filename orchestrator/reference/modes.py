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
from scipy.optimize import brentq

from fmus.hull.column_loads import StripKinematics
from fmus.hull.equilibrium import stable_equilibrium
from fmus.hull.hydrostatics import hydrostatics
from fmus.hull.pitch_dynamics import RigidHull

__all__ = ["Mode", "ModalAnalysis", "natural_modes"]


@dataclass
class Mode:
    """One natural mode. ``shape`` is the tendon's lateral displacement at ``heights`` [m above the
    anchor] (the top last), scaled to a largest |value| of 1; ``pitch`` the hull's pitch [rad] with that
    scaling. ``surge_participation`` and ``pitch_participation`` are the mode's share of the static
    response of hull surge to a lateral force at the hinge, and of pitch to a pitch moment.

    The energy split: of the mode's kinetic energy, the share in the tendon's own lateral motion
    (``tendon_energy``) and the hull's (the rest), the hull's divided between its pitch about the
    hinge (``pitch_energy``), its translation with the hinge (``hull_surge_energy``) and, on the
    elastic spring, its heave (``heave_energy``) in proportion to M_phiphi phi'^2, M_YY Y'^2 and
    M_XX X'^2. ``label`` follows from it (see :func:`_label`)."""
    frequency_hz: float
    shape: np.ndarray
    pitch: float
    top_surge: float
    tendon_nodes_crossings: int
    surge_participation: float
    pitch_participation: float
    tendon_energy: float = 0.0
    pitch_energy: float = 0.0
    hull_surge_energy: float = 0.0
    heave_energy: float = 0.0          # the hull's vertical motion (the elastic spring's; 0 otherwise)
    label: str = ""

    def as_dict(self) -> dict:
        return {"frequency_hz": self.frequency_hz, "label": self.label, "top_surge": self.top_surge,
                "pitch_rad": self.pitch, "tendon_zero_crossings": self.tendon_nodes_crossings,
                "surge_participation": self.surge_participation, "pitch_participation": self.pitch_participation,
                "tendon_energy": self.tendon_energy, "pitch_energy": self.pitch_energy,
                "hull_surge_energy": self.hull_surge_energy}


@dataclass
class ModalAnalysis:
    """The modes of one preset, ascending in frequency, and the equilibrium they are taken about."""
    tendon_model: str
    equilibrium_pitch_rad: float
    equilibrium_tension_N: float
    heights: np.ndarray
    modes: list[Mode] = field(default_factory=list)
    equilibrium_offset_m: float = 0.0      # the hinge's surge at the equilibrium (a current moves it)
    all_modes: list[Mode] = field(default_factory=list, repr=False)   # every mode, of which ``modes`` are the first

    def dominant(self, kind: str) -> Mode:
        """The hull's mode of ``kind`` among all modes (however many were asked for): "pitch", the mode with
        the largest share of its kinetic energy in the hull's pitch (labelled ``hull pitch`` when that share
        is above a third); "surge", the ``pendulum surge`` mode, else the mode with the largest share of the
        static surge response."""
        every = self.all_modes or self.modes
        if kind == "pitch":
            return max(every, key=lambda m: m.pitch_energy)
        if kind != "surge":
            raise ValueError(f"kind = {kind!r}: choose 'surge' or 'pitch'")
        pend = [m for m in every if m.label == "pendulum surge"]
        return pend[0] if pend else max(every, key=lambda m: m.surge_participation)

    def as_dict(self) -> dict:
        return {"tendon_model": self.tendon_model, "equilibrium_pitch_rad": self.equilibrium_pitch_rad,
                "equilibrium_offset_m": self.equilibrium_offset_m,
                "equilibrium_tension_N": self.equilibrium_tension_N,
                "dominant_surge_hz": self.dominant("surge").frequency_hz,
                "dominant_pitch_hz": self.dominant("pitch").frequency_hz,
                "modes": [m.as_dict() for m in self.modes]}


def _label(modes: list[Mode]) -> None:
    """Name each mode by what moves. ``hull pitch``: the mode with the largest share of its kinetic
    energy in the hull's pitch, when that share is above a third (a hull has one pitch; where the
    pitch shares its frequency with a tendon mode the energy spreads, and no mode takes the name).
    ``hull heave`` (the elastic spring's): the mode with the largest share in the hull's heave, above a
    third. ``pendulum surge``: the lowest mode whose energy is mostly the hull's translation, or (a light hull)
    whose tendon swings without a node to a top that moves most. Else ``tendon n``, n counting these in
    frequency: the tendon's own modes, near the pinned-pinned string's n f_1."""
    ip = max(range(len(modes)), key=lambda i: modes[i].pitch_energy) if modes else -1
    pitch = ip if ip >= 0 and modes[ip].pitch_energy > 1 / 3 else -1
    ih = max(range(len(modes)), key=lambda i: modes[i].heave_energy) if modes else -1
    heave = ih if ih >= 0 and ih != pitch and modes[ih].heave_energy > 1 / 3 else -1
    pend = next((i for i, m in enumerate(modes) if i not in (pitch, heave) and (
        m.hull_surge_energy >= 0.5 or (m.tendon_nodes_crossings == 0 and abs(m.top_surge) >= 0.999))), -1)
    n = 0
    for i, m in enumerate(modes):
        if i == pitch:
            m.label = "hull pitch"
        elif i == heave:
            m.label = "hull heave"
        elif i == pend:
            m.label = "pendulum surge"
        else:
            n += 1
            m.label = f"tendon {n}"


def _solve(M, K, lateral, top_index, pitch_index, heights, n_modes, model, eq, tendon_mass, hull_mass,
           heave_index=None):
    """The modes of ``K x = w^2 M x``. ``tendon_mass``: the tendon's own lateral masses on the ``lateral``
    unknowns [kg] (zeros for the massless spring); ``hull_mass``: the hull's 3 x 3 mass matrix of
    (X, Y, phi) at the equilibrium, for the energy split."""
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
    # every mode is built and named, then the first n_modes kept: a name comes from the mode's own energy
    # split among all of them, not from how many are asked for
    for i in range(w2.size):
        v = vecs[lateral, i]
        # scaled by the largest lateral displacement; a mode without one (pure pitch) by its pitch
        scale = np.max(np.abs(v)) if np.max(np.abs(v)) > 1e-9 * np.max(np.abs(vecs[:, i])) else abs(vecs[pitch_index, i])
        if not scale > 1e-12 * np.max(np.abs(vecs[:, i])):
            scale = float(np.max(np.abs(vecs[:, i])))      # a pure heave: neither lateral motion nor pitch
        v = v / scale
        sign = 1.0 if v[np.argmax(np.abs(v))] >= 0 else -1.0
        v = sign * v
        # sign changes of the shape where it is not small (a node's neighbourhood is not a half-wave)
        crossings = int(np.count_nonzero(np.diff(np.sign(v[np.abs(v) > 0.02])) != 0))
        x = vecs[:, i]
        total = float(x @ M @ x)
        tendon = float(np.sum(tendon_mass * x[lateral] ** 2)) / total
        y, ph = x[top_index], x[pitch_index]
        ep, ey = hull_mass[2, 2] * ph * ph, hull_mass[1, 1] * y * y
        eh = hull_mass[0, 0] * x[heave_index] ** 2 if heave_index is not None else 0.0
        pitch_share = float(ep / (ep + ey + eh)) if ep + ey + eh > 0 else 0.0
        heave_share = float(eh / (ep + ey + eh)) if ep + ey + eh > 0 else 0.0
        out.modes.append(Mode(frequency_hz=math.sqrt(w2[i]) / (2 * math.pi), shape=v,
                              pitch=float(sign * vecs[pitch_index, i] / scale),
                              top_surge=float(v[-1]),
                              tendon_nodes_crossings=crossings,
                              surge_participation=float(surge_terms[i]),
                              pitch_participation=float(pitch_terms[i]),
                              tendon_energy=tendon, pitch_energy=(1 - tendon) * pitch_share,
                              hull_surge_energy=(1 - tendon) * (1 - pitch_share - heave_share),
                              heave_energy=(1 - tendon) * heave_share))
    _label(out.modes)
    out.all_modes = list(out.modes)
    del out.modes[n_modes:]
    return out


def _beam_modes(sc, n_modes: int) -> ModalAnalysis:
    from orchestrator.reference.monolithic import MonolithicTLP
    # about the static equilibrium in still water, or under the steady current when there is one
    current = sc["waves"]["current_profile"] != 0
    calm = sc.with_overrides({"run": {"forcing": "all" if current else "none", "initial_offset": 0.0},
                              "waves": {"Hs": 0.0}})
    m = MonolithicTLP.from_scenario(calm)
    N = m.N
    z0 = m.static_equilibrium() if current else np.concatenate([np.zeros(N), [m.phi]])
    node, strip, eta = m.sea(0.0, z0[:N], m.hull_coordinates(z0[:N], z0[N])[0])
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
    q0 = m.hull_coordinates(z0[:N], z0[N])[0]
    Mh = m.hull.mass_matrix(q0, hydrostatics(m.hull.props, q0[0], q0[2], 0.0).submerged_length)
    res = _solve(M, K, np.arange(N), N - 1, N, m.beam.node_heights(), n_modes, "beam", eq, m.beam.mass, Mh)
    res.equilibrium_offset_m = float(z0[N - 1])
    if current:
        # the current's equilibrium, not the still water's: its pitch and the hull's vertical pull on the
        # tendon there (the generalised vertical force at rest: buoyancy, weight and the current's drag)
        res.equilibrium_pitch_rad = float(z0[N])
        res.equilibrium_tension_N = float(m.residual(z0, zero, zero, node, strip, eta)[1][4][0])
    return res


def spring_rest_height(hp, length: float, EA: float) -> float:
    """The hinge height [m] at rest on the spring of unstretched ``length`` [m] and axial stiffness ``EA``
    [N] (0: inextensible): where the chord ``length (1 + T / EA)`` and the hull's tension T at that height
    agree (the rule of the co-simulation's start, ``orchestrator.engine.initialise.rest_state``)."""
    if EA <= 0.0:
        return float(length)
    def gap(x):
        return length * (1.0 + stable_equilibrium(hp, x).tension / EA) - x
    hi = length * (1.0 + stable_equilibrium(hp, length).tension / EA)
    return float(brentq(gap, length, hi, xtol=1e-12, rtol=1e-15)) if gap(hi) < 0 else float(hi)


def _spring_modes(sc, n_modes: int) -> ModalAnalysis:
    tp = sc.beam_properties()
    hp = sc.hull_properties()
    EA = float(sc["tendon"]["EA"])
    # about the consistent rest state: the stretched chord carrying the tension the hull pulls with there
    L = spring_rest_height(hp, tp.length, EA)
    eq = stable_equilibrium(hp, L)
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
    res = _solve(M, K, np.array([top]), top, dofs.index(2), heights, n_modes, "spring", eq, np.zeros(1), Mh,
                 heave_index=0 if EA > 0 else None)
    for mode in res.all_modes:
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
