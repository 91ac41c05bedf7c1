"""The hull whose faces cross the surface: the wet volume of the cut cylinder in every position, its
continuity, its tangent, and the energy of a hull that swings its top under water.

The reference is a different calculation from the kernel's: the kernel integrates chords parallel
to the axis in closed form; here the wet part is integrated along the axis, each cross-section a
circular segment cut by the waterline (scipy's adaptive quadrature, with the face crossings as
break points).
"""
import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad

from fmus.hull.hydrostatics import BOTTOM_DRY, TOP_WET, buoyancy, face_flags, wet_volume
from fmus.hull.pitch_dynamics import RigidHull
from fmus.hull.properties import HullProperties

R, H = 15.0, 50.0          # the paper's hull: radius and length [m]
CASE2 = HullProperties(mass=4.53e6, inertia_cm=1.71e6)


def _segment(d):
    """Area of the disc of radius R beyond the chord at distance d from its centre, and its first
    moment about the centre line (both toward the side beyond the chord)."""
    if d <= -R:
        return math.pi * R * R, 0.0
    if d >= R:
        return 0.0, 0.0
    return R * R * math.acos(d / R) - d * math.sqrt(R * R - d * d), 2.0 / 3.0 * (R * R - d * d) ** 1.5


def quadrature(L, t):
    """(V, S_a, S_t) of the wet part by integration along the axis: at zeta the wet part of the
    section is where s t > zeta - L (s across the axis, toward the low side)."""
    sgn = 1.0 if t > 0 else -1.0

    def section(z):
        return _segment((z - L) / abs(t))
    reach = R * abs(t)
    pts = sorted({min(H, max(0.0, L - reach)), min(H, max(0.0, L + reach))})
    o = dict(points=pts, epsabs=0.0, epsrel=1e-13, limit=200)
    V = quad(lambda z: section(z)[0], 0.0, H, **o)[0]
    Sa = quad(lambda z: z * section(z)[0], 0.0, H, **o)[0]
    St = sgn * quad(lambda z: section(z)[1], 0.0, H, **o)[0]
    return V, Sa, St


def _regime(L, t):
    return face_flags(R, H, L, math.atan(t))


def _cases(n, seed):
    """(L, t) over random tilts up to 60 degrees, with the waterline drawn to put it through each face
    and past both (below the bottom and above the top)."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        phi = rng.uniform(0.01, math.pi / 3) * rng.choice([-1.0, 1.0])
        reach = R * abs(math.tan(phi))
        lo, hi = {0: (reach, H - reach), 1: (H - reach, H + reach), 2: (-reach, reach),
                  3: (H + reach, H + reach + 10.0), 4: (-reach - 10.0, -reach)}[k % 5]
        if lo >= hi:        # a steep tilt: the two faces' crossings overlap
            lo, hi = -reach, H + reach
        out.append((rng.uniform(lo, hi), math.tan(phi)))
    return out


def test_wet_volume_and_centre_against_quadrature_in_every_position():
    """Volume and both first moments within 1e-9 of the whole volume (and its moments) for 400
    positions, among them every regime: the paper's (bottom wet, top dry), the top face cut, the
    bottom face cut, both, wholly under water (capped at the whole volume) and wholly dry."""
    Vt = math.pi * R * R * H
    seen = set()
    for L, t in _cases(400, 1):
        V, Sa, St = wet_volume(R, H, L, t)[:3]
        Vq, Saq, Stq = quadrature(L, t)
        assert abs(V - Vq) <= 1e-9 * Vt
        assert abs(Sa - Saq) <= 1e-9 * Vt * H
        assert abs(St - Stq) <= 1e-9 * Vt * R
        reach = R * abs(t)
        seen.add("under" if L - reach >= H else "dry" if L + reach <= 0 else _regime(L, t))
        if L - reach >= H:
            assert V == pytest.approx(Vt, rel=1e-14)
        if L + reach <= 0:
            assert V == 0.0
    assert seen == {0, TOP_WET, BOTTOM_DRY, TOP_WET | BOTTOM_DRY, "under", "dry"}


def test_upright_cylinder_and_the_papers_arm():
    """Upright: the wet volume is the cylinder below the surface, capped at its ends; tilted with both
    faces clear, the paper's eq. 26 arm."""
    for L in (-3.0, 0.0, 12.5, 50.0, 61.0):
        V, Sa, St = wet_volume(R, H, L, 0.0)[:3]
        Lw = min(max(L, 0.0), H)
        assert V == pytest.approx(math.pi * R * R * Lw, rel=1e-14, abs=1e-9)
        assert Sa == pytest.approx(math.pi * R * R * Lw**2 / 2, rel=1e-14, abs=1e-9) and St == 0.0
    phi = 0.3
    Fb, arm = buoyancy(500.0, 0.0, 1.0, R, H, 470.0, phi)[1:3]
    L = 30.0 / math.cos(phi)
    paper = ((2 * R) ** 2 / (32 * L) * (2 + math.tan(phi) ** 2) + L / 2) * math.sin(phi)
    assert Fb == pytest.approx(L, rel=1e-13)          # rho g f_V pi R^2 = 1: Fb is the volume / (pi R^2)
    assert arm == pytest.approx(paper, rel=1e-13)


def _forces(X, phi, length=H):
    out = buoyancy(500.0, 0.0, 1.0, R, length, X, phi)
    return np.array([out[1], -out[1] * out[2]]), np.array([[out[7], out[8]], [out[9], out[10]]])


def test_tangent_is_the_derivative_and_symmetric_in_every_regime():
    """d(buoyancy, moment)/d(X, phi) of the kernel against central differences (O(h^2) error, below
    1e-6 of the entries' scale), and dFb/dphi = dMom/dX: both derive from the displaced water's
    potential."""
    for L, t in _cases(100, 2):
        phi = math.atan(t)
        X = 500.0 - L * math.cos(phi)
        F, J = _forces(X, phi)
        fd = np.empty((2, 2))
        for j, h in enumerate((1e-4, 1e-6)):
            e = np.array([h, 0.0]) if j == 0 else np.array([0.0, h])
            fd[:, j] = (_forces(X + e[0], phi + e[1])[0] - _forces(X - e[0], phi - e[1])[0]) / (2 * h)
        scale = np.abs(fd).max(axis=1, keepdims=True) + 1e-3
        assert np.all(np.abs(J - fd) <= 1e-6 * scale + 1e-6), (L, t, J, fd)
        assert J[0, 1] == pytest.approx(J[1, 0], rel=1e-9, abs=1e-9)


def test_buoyancy_and_moment_are_continuous_across_each_face_crossing():
    """At each crossing (the waterline reaching the top face's low rim, submerging its high rim,
    leaving the bottom face's high rim, uncovering its low rim) the force and the moment change by no
    more than their slope times the step, and so do their derivatives (no jump in the tangent
    either, away from the upright hull, whose flat faces meet the surface all at once)."""
    eps = 1e-7
    for phi in (0.05, 0.3, 0.6, -0.45, 1.0):
        reach = R * abs(math.tan(phi))
        for Lc in (H - reach, H + reach, reach, -reach):
            Xc = 500.0 - Lc * math.cos(phi)
            Fa, Ja = _forces(Xc - eps, phi)
            Fb, Jb = _forces(Xc + eps, phi)
            slope = np.abs(Ja).max() + np.abs(Jb).max()
            floor = 1e-12 * H * H          # rounding, where the wet part vanishes
            assert np.all(np.abs(Fa - Fb) <= 4 * eps * slope + floor)
            # the tangent's scale: that of the hull half under water at this tilt
            scale = np.abs(_forces(500.0 - 0.5 * H * math.cos(phi), phi)[1]).max()
            assert np.all(np.abs(Ja - Jb) <= 1e-6 * scale)


def _potential(p, X, phi):
    """The hydrostatic potential rho g f_V int_wet (h - z) dV [J] (its gradient is minus the buoyancy
    force and moment), from the quadrature, and gravity's."""
    L = (p.water_depth - X) / math.cos(phi)
    V, Sa, St = quadrature(L, math.tan(phi))
    K = p.water_density * p.g * p.volume_factor
    hydro = K * ((p.water_depth - X) * V - math.cos(phi) * Sa + math.sin(phi) * St)
    return hydro + p.mass * p.g * p.cm_height * math.cos(phi)


def test_energy_is_kept_through_a_forced_submergence():
    """The Case 2 hull in calm water, drag and added mass off (a conservative system: the pitch
    inertia is then constant), hinge held, released from 0.72 rad: its top's low rim starts 2.3 m
    under water, and it swings over upright to -0.72 rad and back, its top crossing the surface on
    either side. The kinetic plus potential energy (the potential from the quadrature, not from the
    kernel) stays within 1e-5 of the swing's energy over 30 s with the trapezoidal rule, whose energy
    error is O((omega dt)^2 / 12), about 1e-7 at dt = 2 ms (3.6e-7 measured)."""
    p = dataclasses.replace(CASE2, CD=0.0, added_mass="none", hht_alpha=0.0, max_substep=0.002,
                            max_pitch=1.2)
    phi0 = 0.72
    hull = RigidHull(p, 470.0, 0.0, phi0, hinge="fixed")
    assert hull.faces() & TOP_WET
    E0 = _potential(p, 470.0, phi0)
    energies, pitches, flags = [], [], []
    for _ in range(600):
        hull.advance(0.05)
        energies.append(hull.kinetic_energy() + _potential(p, 470.0, float(hull.q[2])))
        pitches.append(float(hull.q[2]))
        flags.append(hull.faces() & TOP_WET)
    swing = E0 - min(_potential(p, 470.0, f) for f in np.linspace(min(pitches), max(pitches), 200))
    assert min(pitches) < -0.7 and max(pitches) > 0.7       # over both equilibria (+-0.46) and upright
    crossings = int(np.sum(np.abs(np.diff(flags)) > 0))
    assert crossings >= 4                                    # in and out of the water, twice or more
    assert np.max(np.abs(np.array(energies) - E0)) <= 1e-5 * swing
