"""The rigid hull against closed forms: hydrostatics of a tilted cylinder, pitch frequency, equilibria, Morison."""
import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import dblquad
from scipy.optimize import brentq

from fmus.common.checks import ModelAssumptionError, ParameterError
from fmus.hull.column_loads import StripKinematics, column_loads
from fmus.hull.equilibrium import pitch_equilibria, pitch_stiffness, stable_equilibrium, static_moment
from fmus.hull.hydrostatics import BOTTOM_DRY, TOP_WET, hydrostatics
from fmus.hull.pitch_dynamics import RigidHull, SeaAtHull
from fmus.hull.properties import HullProperties

CASE1 = HullProperties(mass=453.0, inertia_cm=171.0)
CASE2 = HullProperties(mass=4.53e6, inertia_cm=1.71e6)
RHO_G = 1025 * 9.81


def test_paper_buoyancy_and_tensions_at_rest():
    hs = hydrostatics(CASE1, 470.0, 0.0)
    assert hs.submerged_length == pytest.approx(30.0)
    assert hs.buoyancy == pytest.approx(53.307e6, rel=1e-4)
    assert hs.buoyancy - CASE1.mass * 9.81 == pytest.approx(53.303e6, rel=1e-4)
    assert hs.buoyancy - CASE2.mass * 9.81 == pytest.approx(8.868e6, rel=1e-3)


@pytest.mark.parametrize("phi", [0.05, 0.2, 0.45])
def test_buoyancy_and_arm_against_tilted_cylinder_geometry(phi):
    """Volume and centre of buoyancy by quadrature over the wetted part of a tilted cylinder."""
    p = HullProperties(volume_factor=1.0)
    X, eta = 468.0, 0.7
    hs = hydrostatics(p, X, phi, eta)
    R, surface = p.radius, p.water_depth + eta

    # body coordinates: zeta along the axis from the hinge, xi across (in the tilt plane), chi out of plane.
    # a point is wet when X + zeta cos(phi) - xi sin(phi) <= surface; integrate the wet axial extent over the disc.
    def wet_len(xi):
        return min(max((surface - X + xi * math.sin(phi)) / math.cos(phi), 0.0), p.length)

    def over_disc(fn):
        return dblquad(lambda chi, xi: fn(xi), -R, R, lambda xi: -math.sqrt(R * R - xi * xi),
                       lambda xi: math.sqrt(R * R - xi * xi), epsabs=1e-9, epsrel=1e-11)[0]

    V = over_disc(wet_len)
    m_xi = over_disc(lambda xi: xi * wet_len(xi))
    m_zeta = over_disc(lambda xi: 0.5 * wet_len(xi) ** 2)
    assert hs.volume == pytest.approx(V, rel=1e-8)
    zeta_b, xi_b = m_zeta / V, m_xi / V
    assert hs.cb_axial == pytest.approx(zeta_b, rel=1e-7)
    assert hs.cb_transverse == pytest.approx(xi_b, rel=1e-7)
    # horizontal distance from the hinge to the centre of buoyancy = the paper's arm l_b
    horiz = zeta_b * math.sin(phi) + xi_b * math.cos(phi)
    assert hs.arm == pytest.approx(horiz, rel=1e-7)
    # tilting increases the submerged volume: L_HS = (d + eta - X)/cos(phi)
    assert hs.volume == pytest.approx(p.section_area * (surface - X) / math.cos(phi), rel=1e-12)


def test_volume_factor_scales_buoyancy_only():
    full = hydrostatics(HullProperties(volume_factor=1.0), 470.0, 0.3)
    quarter = hydrostatics(HullProperties(volume_factor=0.25), 470.0, 0.3)
    assert quarter.buoyancy == pytest.approx(0.25 * full.buoyancy, rel=1e-14)
    assert quarter.arm == full.arm


def pitch_free_vibration(props, phi0, T=20.0, h=0.002):
    hull = RigidHull(props, 470.0, 0.0, phi0, hinge="fixed")
    ts, phis = [], []
    for k in range(int(round(T / h))):
        hull.advance(h)
        ts.append((k + 1) * h)
        phis.append(hull.q[2])
    return np.array(ts), np.array(phis), hull


def measured_period(t, x):
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    tc = t[up] - x[up + 1] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])   # interpolated crossings
    return np.diff(tc).mean()


@pytest.mark.parametrize("reading", ["none", "strip", "scaled", "lumped"])
def test_small_pitch_natural_frequency_with_hinge_fixed(reading):
    """omega = sqrt(k_phi / J), k_phi = F_b (DH^2/(16 L_HS) + L_HS/2) - M g a (Case 1, no drag), with
    J the pitch inertia about the hinge plus the column's added mass under each reading: m_a L_HS^3 / 3
    spread along the axis (m_a = (CM - 1) rho pi DH^2/4 per length, times the volume factor when
    ``scaled``), or m_a L_HS a^2 lumped at the centre of mass."""
    p = HullProperties(mass=453.0, inertia_cm=171.0, CD=0.0, hht_alpha=0.0, max_substep=0.0005, added_mass=reading)
    k = pitch_stiffness(p, 470.0)
    assert k == pytest.approx(53.307e6 * (900 / 480 + 15) - 453 * 9.81 * 25, rel=1e-4)
    m_a = {"none": 0.0, "strip": 1.0, "scaled": 0.25, "lumped": 1.0}[reading] * 1025.0 * math.pi * 15.0**2
    assert p.added_mass_per_length == pytest.approx(m_a, rel=1e-12)
    J = p.inertia_hinge + (m_a * 30.0 * 25.0**2 if reading == "lumped" else m_a * 30.0**3 / 3)
    omega = math.sqrt(k / J)
    h = 0.0005 if reading == "none" else 0.005
    t, phi, _ = pitch_free_vibration(p, 1e-4, T=3 * 2 * math.pi / omega, h=h)
    period = measured_period(t, phi)
    # trapezoidal period error (omega dt)^2/12 < 1e-4; amplitude effects O(phi0^2) ~ 1e-8
    assert 2 * math.pi / period == pytest.approx(omega, rel=2e-4)
    # upright is the equilibrium: starting upright and at rest, nothing moves
    hull = RigidHull(p, 470.0, 0.0, 0.0, hinge="fixed")
    hull.advance(1.0)
    assert hull.q[2] == 0.0


def test_case2_upright_is_unstable_and_model_settles_at_root_of_moment_balance():
    assert pitch_stiffness(CASE2, 470.0) < 0
    eqs = pitch_equilibria(CASE2, 470.0)
    assert not eqs[0].stable and eqs[0].pitch == 0.0
    tilted = stable_equilibrium(CASE2, 470.0)
    # independent root-find of M g a sin(phi) = rho g f_V pi R^2 L(phi) l_b(phi), L = 30/cos(phi)
    R, L0 = 15.0, 30.0

    def balance(phi):
        L = L0 / math.cos(phi)
        arm = (900 / (32 * L) * (2 + math.tan(phi) ** 2) + L / 2) * math.sin(phi)
        return 4.53e6 * 9.81 * 25 * math.sin(phi) - RHO_G * 0.25 * math.pi * R * R * L * arm

    phi_star = brentq(balance, 0.1, 0.7, xtol=1e-14)
    assert tilted.pitch == pytest.approx(phi_star, abs=1e-10)
    assert math.degrees(phi_star) == pytest.approx(26.51, abs=0.01)
    # the dynamic model, released near upright in still water, swings about phi* while drag slowly damps it
    # (quadratic drag: the amplitude decays like 1/t); the window means approach phi*
    props = HullProperties(mass=4.53e6, inertia_cm=1.71e6, max_substep=0.1)
    t, phi, hull = pitch_free_vibration(props, 0.01, T=1000.0, h=0.1)
    amps, means = [], []
    for t0 in (100.0, 400.0, 900.0):
        win = (t > t0) & (t <= t0 + 100.0)
        amps.append(np.ptp(phi[win]))
        means.append(phi[win].mean())
    assert amps[0] > amps[1] > amps[2]
    assert abs(means[-1] - phi_star) < 1e-3 and abs(means[-1] - phi_star) < abs(means[0] - phi_star) + 1e-4
    assert phi[(t > 900)].min() < phi_star < phi[(t > 900)].max()


@pytest.mark.parametrize("props,upright", [(CASE1, True), (CASE2, False),
                                           (HullProperties(mass=4.53e6, inertia_cm=1.71e6, volume_factor=0.5), True)])
def test_equilibria_versus_mass_and_volume(props, upright):
    e = stable_equilibrium(props, 470.0)
    assert (e.pitch == 0.0) == upright
    assert static_moment(props, 470.0, e.pitch) == pytest.approx(0.0, abs=1e-3)
    assert e.tension > 0


def test_morison_uniform_steady_current_on_upright_column():
    p = HullProperties(n_strips=20)
    U = 1.3
    kin = StripKinematics(np.full(20, U), np.zeros(20), np.zeros(20), np.zeros(20))
    Q, dQ = column_loads(p, np.array([470.0, 0.0, 0.0]), np.zeros(3), 30.0, kin)
    F = 0.5 * 1025 * 1.0 * 30.0 * U**2 * 30.0
    assert Q[1] == pytest.approx(F, rel=1e-14)
    assert Q[0] == pytest.approx(0.0, abs=1e-6)
    assert Q[2] == pytest.approx(F * 15.0, rel=1e-14)        # acts at mid-depth of the wetted column
    # a hull moving with the current feels nothing
    Q2, _ = column_loads(p, np.array([470.0, 0.0, 0.0]), np.array([0.0, U, 0.0]), 30.0, kin)
    assert np.allclose(Q2, 0.0, atol=1e-9)
    # drag derivative in the surge velocity: -rho CD D |U| L
    assert dQ[1, 1] == pytest.approx(-1025 * 30.0 * U * 30.0, rel=1e-14)


def test_morison_uniform_oscillating_flow():
    p = HullProperties(n_strips=10)
    U, w = 2.0, 0.7
    L = 30.0
    for t in np.linspace(0, 10, 17):
        u, du = U * math.cos(w * t), -U * w * math.sin(w * t)
        kin = StripKinematics(np.full(10, u), np.zeros(10), np.full(10, du), np.zeros(10))
        Q, _ = column_loads(p, np.array([470.0, 0.0, 0.0]), np.zeros(3), L, kin)
        exact = (0.5 * 1025 * 1.0 * 30.0 * abs(u) * u + 2.0 * 1025 * math.pi * 15.0**2 * du) * L
        assert Q[1] == pytest.approx(exact, rel=1e-13, abs=1e-6)


def test_volume_factor_scales_the_inertia_force_only_in_the_scaled_reading():
    """The paper's factor reduces the buoyancy's volume (eq. 34); the Morison inertia force acts on the
    full section in every reading but ``scaled``, where it is times the volume factor."""
    kin = StripKinematics(np.zeros(10), np.zeros(10), np.full(10, 0.4), np.zeros(10))
    q = np.array([470.0, 0.0, 0.0])
    full, _ = column_loads(HullProperties(), q, np.zeros(3), 30.0, kin)
    assert full[1] == pytest.approx(2.0 * 1025 * math.pi * 15.0**2 * 0.4 * 30.0, rel=1e-14)
    for reading in ("lumped", "none"):
        assert column_loads(HullProperties(added_mass=reading), q, np.zeros(3), 30.0, kin)[0][1] == full[1]
    scaled, _ = column_loads(HullProperties(added_mass="scaled"), q, np.zeros(3), 30.0, kin)
    assert scaled[1] == pytest.approx(0.25 * full[1], rel=1e-14)


def test_tilted_column_load_is_normal_to_axis():
    p = HullProperties(n_strips=10)
    phi = 0.3
    kin = StripKinematics(np.full(10, 1.0), np.zeros(10), np.zeros(10), np.zeros(10))
    Q, _ = column_loads(p, np.array([470.0, 0.0, phi]), np.zeros(3), 30.0, kin)
    # force direction (-sin, cos): perpendicular to the axis (cos, sin)
    assert Q[0] * math.cos(phi) + Q[1] * math.sin(phi) == pytest.approx(0.0, abs=1e-6)
    un = math.cos(phi) * 1.0
    assert math.hypot(Q[0], Q[1]) == pytest.approx(0.5 * 1025 * 30.0 * un * un * 30.0, rel=1e-13)


def test_free_body_hinge_force_gives_newtons_law_for_the_centre_of_mass():
    """The sign of the inertia coupling (eq. 36 misprint): with no water and no gravity, a constant force at
    the hinge accelerates the centre of mass by F/M whatever the pitch does; the angular momentum about the
    centre of mass changes by the hinge force's moment."""
    p = HullProperties(mass=1000.0, inertia_cm=500.0, water_density=1e-12, g=1e-12, CD=0.0, CM=0.0, added_mass="none",
                       hht_alpha=0.0, max_substep=0.0002)
    hull = RigidHull(p, 480.0, 0.0, 0.2, hinge="free")   # water and gravity are all but switched off
    F = np.array([0.0, 50.0])   # force of the hull on the tendon; the hull feels -F
    T = 0.5
    cm0 = hull.centre_of_mass()
    hinge0 = hull.q[:2].copy()
    for _ in range(2500):
        hull.advance(T / 2500, F)
    cm1 = hull.centre_of_mass()
    # CM displacement 1/2 (-F/M) T^2 from rest, while the hinge swings metres around the CM; the
    # trapezoidal error (second order, checked: x25 for 5x the step) is 4e-7 m here
    assert np.max(np.abs(hull.q[:2] - hinge0)) > 2.0
    np.testing.assert_allclose(cm1 - cm0, 0.5 * (-F / p.mass) * T**2, rtol=0, atol=1e-6)
    # with eq. (36)'s printed sign of the coupling term the centre of mass would not follow Newton's law:
    # the pitch equation's M a Y'' cos(phi) enters with the sign of J_H phi''
    assert hull.q[2] > 0.2   # a force -F_y at the hinge, below the CM, spins the hull forward


def test_free_hull_held_by_fixed_hinge_reaction_stays_put():
    sea = SeaAtHull(0.5, 0.1, StripKinematics(np.full(10, 0.3), np.zeros(10), np.full(10, 0.05), np.zeros(10)))
    fixed = RigidHull(CASE2, 470.0, 0.0, 0.3, hinge="fixed")
    fixed.advance(0.01, sea=sea)
    free = RigidHull(CASE2, 470.0, 0.0, 0.3, hinge="free")
    free.advance(0.01, fixed.reaction, sea)
    # the reaction varies over the step while the free hull holds its end value, so the two agree to
    # first order in the step: pitch change within 5 %, hinge drift micrometres (against 1 mm/s^2 * dt^2 scales)
    assert free.q[2] - 0.3 == pytest.approx(fixed.q[2] - 0.3, rel=0.05)
    assert np.max(np.abs(free.q[:2] - [470.0, 0.0])) < 1e-6


def test_free_hull_step_compliance_matches_finite_differences():
    sea = SeaAtHull(0.2, 0.05, StripKinematics(np.full(10, 0.4), np.full(10, 0.1), np.full(10, 0.05), np.zeros(10)))
    hull = RigidHull(CASE2, 470.0, 1.0, 0.1, hinge="free")
    hull.qd = np.array([0.01, 0.2, 0.01])
    st = hull.get_state()
    f0 = np.array([8.9e6, 1.0e5])
    c = hull.advance(0.05, f0, sea)
    for j, df in ((0, 1e3), (1, 1e3)):
        res = []
        for sgn in (1, -1):
            hull.restore(st)
            f = f0.copy()
            f[j] += sgn * df
            hull.advance(0.05, f, sea)
            res.append(np.concatenate([hull.q[:2], hull.qd[:2]]))
        fd = (res[0] - res[1]) / (2 * df)
        # the tangent uses the stiffness frozen at the step's start and leaves out dM/dq a: a Jacobian for
        # the coupling's Newton step (it sets the convergence rate, not the converged answer); within 3 %
        # of each column's largest entry suffices
        np.testing.assert_allclose(c.position[:, j], fd[:2], rtol=0, atol=0.03 * np.abs(fd[:2]).max())
        np.testing.assert_allclose(c.velocity[:, j], fd[2:], rtol=0, atol=0.03 * np.abs(fd[2:]).max())
    # a force on the tendon pushes the hull the other way
    assert c.position[1, 1] < 0 and c.velocity[1, 1] < 0


@pytest.mark.parametrize("max_substep,rtol,reading", [(0.05, 0.05, "none"), (0.01, 0.25, "none"),
                                                       (0.05, 0.15, "strip")])
def test_prescribed_hinge_impedance_matches_finite_differences(max_substep, rtol, reading):
    """d(step-average force on the tendon)/d(hinge end state): the Newton matrix of the motion/force coupling.

    With one substep per macro step the dominant entries agree within 5 %. With the default five, the
    stiffness frozen at the step's start is carried through five substeps of the light hull's 56 rad/s
    pitch about its hinge (2.8 rad of phase per 0.05 s step), and the pitch-mediated cross terms of
    Case 1 come out up to 17 % low: still a Newton matrix with a contraction well below one (the
    coupled runs converge in 2 to 3 iterations), which is what it is for. With the column's added mass
    (the default) the mass matrix grows with the submerged length, which heave and pitch change; the
    tangent leaves that dM/dq out, and the largest entry it moves (surge force against end surge
    velocity) comes out 13 % low."""
    sea = SeaAtHull(0.3, 0.1, StripKinematics(np.full(10, 0.4), np.full(10, 0.1), np.full(10, 0.05), np.zeros(10)))
    for props in (CASE1, CASE2):
        props = dataclasses.replace(props, max_substep=max_substep, added_mass=reading)
        hull = RigidHull(props, 470.0, 0.5, 0.05, hinge="prescribed")
        hull.qd = np.array([0.0, 0.1, 0.01])
        st = hull.get_state()
        end = np.array([470.0 - 1e-3, 0.51, -0.01, 0.12])
        hull.advance(0.05, sea=sea, hinge_end=end)
        Z = hull.impedance.copy()
        fd = np.zeros((2, 4))
        for j, d in enumerate((1e-5, 1e-5, 1e-4, 1e-4)):
            out = []
            for sgn in (1, -1):
                hull.restore(st)
                e = end.copy()
                e[j] += sgn * d
                hull.advance(0.05, sea=sea, hinge_end=e)
                out.append(hull.reaction.copy())
            fd[:, j] = (out[0] - out[1]) / (2 * d)
        # the dominant entries (inertia through the hinge path, buoyancy and pitch stiffness: those above
        # 20 % of their row's largest) within 5 %; the tangent freezes the stiffness over the step and
        # leaves out dM/dq, which leaves the small cross terms rougher: it is a Newton matrix
        for i in range(2):
            big = np.abs(fd[i]) >= 0.2 * np.abs(fd[i]).max()
            np.testing.assert_allclose(Z[i][big], fd[i][big], rtol=rtol)
            assert np.all(np.sign(Z[i][big]) == np.sign(fd[i][big]))
    # the hinge follows the prescribed path to the end state exactly
    hull.restore(st)
    hull.advance(0.05, sea=sea, hinge_end=end)
    np.testing.assert_allclose(np.concatenate([hull.q[:2], hull.qd[:2]]), end, rtol=1e-15, atol=1e-15)


@pytest.mark.parametrize("kwargs,where", [(dict(hinge_height=420.0), "hull top"),
                                          (dict(hinge_height=499.0, pitch=0.2), "hull bottom"),
                                          (dict(pitch=1.45), "max_pitch")])
def test_model_range_is_checked_with_time_and_values(kwargs, where):
    """The strict model (``stop_on_submergence``) stops at a face crossing the surface, with the time and
    the face; by default only the pitch limit stops, and the faces are reported by ``faces``."""
    strict = dataclasses.replace(CASE1, stop_on_submergence=True)
    hull = RigidHull(strict, **{"hinge_height": 470.0, **kwargs}, hinge="fixed")
    hull.t = 3.25
    with pytest.raises(ModelAssumptionError) as err:
        hull.advance(0.01)
    assert "t = 3.25 s" in str(err.value) and where in str(err.value)
    hull = RigidHull(CASE1, **{"hinge_height": 470.0, **kwargs}, hinge="fixed")
    if where == "max_pitch":
        with pytest.raises(ModelAssumptionError, match="max_pitch"):
            hull.advance(0.01)
        return
    hull.advance(0.01)
    assert hull.faces() == {"hull top": TOP_WET, "hull bottom": BOTTOM_DRY}[where]


def test_bad_properties_refused():
    with pytest.raises(ParameterError, match="volume_factor"):
        HullProperties(volume_factor=0.0)
    with pytest.raises(ParameterError, match="cm_height"):
        HullProperties(cm_height=60.0)


@pytest.mark.parametrize("props,q,qd", [
    (CASE1, (470.0, 0.5, 0.05), (0.01, 0.3, 0.2)),
    (CASE2, (469.0, -2.0, 0.46), (-0.05, 0.1, -0.02)),
    (HullProperties(), (471.0, 1.0, -0.1), (0.0, -0.4, 0.05)),
    (HullProperties(added_mass="lumped"), (471.0, 1.0, -0.1), (0.0, -0.4, 0.05)),
    (HullProperties(added_mass="scaled"), (471.0, 1.0, -0.1), (0.0, -0.4, 0.05)),
    # the top face crossing the surface, and the bottom face (the hinge 2 m below it)
    (CASE2, (469.0, -2.0, 0.72), (-0.05, 0.1, -0.02)),
    (HullProperties(added_mass="lumped"), (497.0, 1.0, 0.3), (0.0, -0.4, 0.05)),
    # wholly under water
    (CASE2, (500.0 - 55.0, 1.0, 0.2), (0.01, 0.2, 0.03)),
])
def test_analytic_stiffness_is_the_derivative_of_the_forces(props, q, qd):
    """K = -dQ/dq of the kernel (hydrostatics through L_HS(X, phi), gravity, centripetal terms, Morison
    strips with the fluid kinematics held) against central differences of Q; the difference quotient's
    own error is O(h^2), below 1e-6 of the largest entry with these steps."""
    hull = RigidHull(props, *q, hinge="free")
    kin = StripKinematics(np.linspace(0.2, 0.8, 10), np.linspace(-0.1, 0.1, 10), np.linspace(0.1, 0.3, 10),
                          np.linspace(0.0, 0.05, 10))
    q, qd = np.array(q), np.array(qd)
    K = hull.stiffness(q, qd, 0.7, kin)
    fd = np.empty((3, 3))
    for j, h in enumerate((1e-4, 1e-4, 1e-6)):
        e = np.zeros(3)
        e[j] = h
        fd[:, j] = -(hull.forces(q + e, qd, 0.7, kin)[0] - hull.forces(q - e, qd, 0.7, kin)[0]) / (2 * h)
    np.testing.assert_allclose(K, fd, rtol=0, atol=1e-6 * np.max(np.abs(fd)))
    assert np.all(K[:, 1] == 0.0)       # the kinematics are given: nothing depends on the hinge surge
