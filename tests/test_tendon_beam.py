"""The finite-difference beam tendon against closed forms, conservation and its own tangent."""
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.special import j0, y0

from fmus.common.checks import ModelAssumptionError, ParameterError
from fmus.tendon.beam import BeamTendon
from fmus.common.fluid_kinematics import NodeKinematics
from fmus.tendon.properties import TendonProperties

PAPER = TendonProperties()


def test_derived_values_match_model_md():
    p = PAPER
    assert p.steel_area == pytest.approx(0.019392, abs=5e-7)
    assert p.displaced_area == pytest.approx(0.29186, abs=5e-6)
    assert p.area_moment == pytest.approx(8.7088e-4, rel=1e-4)
    assert p.EI == pytest.approx(1.7766e8, rel=1e-4)
    assert p.structural_mass == pytest.approx(151.26, abs=0.005)
    assert p.structural_mass * p.length == pytest.approx(71093, abs=1)
    assert p.added_mass == pytest.approx(299.16, abs=0.005)
    assert p.net_buoyancy == pytest.approx(1450.9, abs=0.05)


def neutral(**kw):
    """Properties with zero net buoyancy: uniform tension along the tendon."""
    p = TendonProperties(**kw)
    return TendonProperties(**{**kw, "water_density": p.density * p.steel_area / p.displaced_area})


def observed_order(errors, ns):
    e, n = np.asarray(errors), np.asarray(ns, dtype=float)
    return np.log(e[:-1] / e[1:]) / np.log(n[1:] / n[:-1])


def test_uniform_tension_frequencies_against_blevins():
    """f_n = n/(2L) sqrt(T/m) sqrt(1 + n^2 pi^2 EI / (T L^2)), pinned-pinned (Blevins, table 8-?)."""
    T = 5.0e7
    ns = (25, 50, 100, 200)
    errs = []
    for N in ns:
        b = BeamTendon(neutral(n_segments=N))
        p = b.props
        assert p.net_buoyancy == pytest.approx(0.0, abs=1e-9)
        w, _ = b.modes(T, top_fixed=True)
        n = np.arange(1, 6)
        L, m = p.length, p.mass_per_length
        exact = n * math.pi / L * np.sqrt(T / m) * np.sqrt(1 + (n * math.pi) ** 2 * p.EI / (T * L**2))
        rel = np.abs(w[:5] / exact - 1)
        # second-order scheme: the relative error is (n pi / N)^2 / 24 for the string part (sin(x)/x
        # of the discrete Laplacian); allow twice that
        assert np.all(rel < 2 * (n * math.pi / N) ** 2 / 24), (N, rel)
        errs.append(rel[2])
    order = observed_order(errs, ns)
    assert np.all(np.abs(order - 2) < 0.1), order


def bessel_string_frequencies(T_top, q, m, L, count):
    """Roots of J0(z_t) Y0(z_b) - J0(z_b) Y0(z_t), z = 2 omega sqrt(m T) / q: string with Te = T_top + q (L - s)."""
    Tb = T_top + q * L

    def f(w):
        zt, zb = 2 * w * math.sqrt(m * T_top) / q, 2 * w * math.sqrt(m * Tb) / q
        return j0(zt) * y0(zb) - j0(zb) * y0(zt)

    # WKB estimate n pi / int sqrt(m/T) ds brackets each root
    wkb = math.pi / (2 * math.sqrt(m) / q * (math.sqrt(Tb) - math.sqrt(T_top)))
    roots = []
    for n in range(1, count + 1):
        roots.append(brentq(f, (n - 0.4) * wkb, (n + 0.4) * wkb, xtol=1e-14))
    return np.array(roots), wkb


@pytest.mark.parametrize("T_top", [8.868e6, 5.3303e7])
def test_linearly_varying_tension_string_against_bessel_solution(T_top):
    ns = (25, 50, 100, 200)
    errs = []
    for N in ns:
        b = BeamTendon(TendonProperties(youngs_modulus=0.0, n_segments=N))
        p = b.props
        exact, wkb = bessel_string_frequencies(T_top, p.net_buoyancy, p.mass_per_length, p.length, 4)
        w, _ = b.modes(T_top, top_fixed=True)
        rel = np.abs(w[:4] / exact - 1)
        n = np.arange(1, 5)
        assert np.all(rel < 2 * (n * math.pi / N) ** 2 / 24), (N, rel)
        errs.append(rel[1])
    # WKB is close for this weakly varying tension (a check of the closed form itself)
    assert exact[0] == pytest.approx(wkb, rel=1e-3)
    order = observed_order(errs, ns)
    assert np.all(np.abs(order - 2) < 0.15), order


def test_static_deflection_under_uniform_load():
    """EI v'''' - T v'' = w, v = v'' = 0 at both ends: closed form with k^2 = T / EI."""
    T, w = 2.0e6, 100.0  # low tension so bending matters: k L ~ 50
    errs = []
    for N in (50, 100, 200):
        b = BeamTendon(neutral(n_segments=N))
        L, EI = b.props.length, b.props.EI
        k = math.sqrt(T / EI)
        x = b.s
        exact = w / (2 * T) * x * (L - x) + w / (T * k**2) * (np.cosh(k * (x - L / 2)) / np.cosh(k * L / 2) - 1)
        v = b.static_deflection(w, T, top_fixed=True)
        errs.append(np.max(np.abs(v - exact)) / np.max(exact))
    assert errs[-1] < 1e-3
    order = observed_order(errs, (50, 100, 200))
    assert np.all(np.abs(order - 2) < 0.2), order


@pytest.mark.parametrize("amp", [1.0, 5.0, 20.0])
def test_setdown_against_geometric_length(amp):
    b = BeamTendon(TendonProperties(n_segments=400))
    L = b.props.length
    b.set_state(amp * np.sin(math.pi * b.s / L))
    # leading-order setdown of the model: 1/2 int v_x^2 = amp^2 pi^2 / (4 L)
    assert b.setdown == pytest.approx(amp**2 * math.pi**2 / (4 * L), rel=2e-5)
    # the geometric truth: the top height H at which the curve v = amp sin(pi s/L), s in [0, L],
    # re-parametrised by height, has arc length L. Arc length of (s - setdown(s), v(s)) is L to
    # O(slope^4): compare the model's setdown with the exact one of a curve y(x) = amp sin(pi x / H)
    def arc(H):
        return quad(lambda x: math.sqrt(1 + (amp * math.pi / H * math.cos(math.pi * x / H)) ** 2), 0, H)[0] - L
    H = brentq(arc, L * 0.9, L)
    exact = L - H
    slope2 = (amp * math.pi / L) ** 2
    assert b.setdown == pytest.approx(exact, rel=slope2)  # relative difference O(slope^2)


def test_undamped_energy_conserved_to_rounding():
    props = TendonProperties(CD=0.0, n_segments=50, max_substep=0.01)
    b = BeamTendon(props)
    T = 5.3303e7
    b.set_state(b.static_shape(2.0, T), top_force=(T, 0.0))
    e0 = sum(b.energy())
    H = 0.05
    es, kinetic = [], []
    for _ in range(4000):  # 200 s, about 70 periods of the first mode
        b.advance(H, (T, 0.0))
        es.append(sum(b.energy()))
        kinetic.append(b.energy()[0])
    es = np.array(es)
    assert np.max(np.abs(es / e0 - 1)) < 1e-10
    # it does vibrate: the energy is traded between strain and kinetic
    assert max(kinetic) > 0.3 * e0


def test_drag_damps_free_vibration_in_still_water():
    T = 5.3303e7
    b = BeamTendon(TendonProperties(CD=1.0, n_segments=50))
    b.set_state(b.static_shape(5.0, T), top_force=(T, 0.0))
    e = [sum(b.energy())]
    tops = []
    for _ in range(1200):  # 60 s
        b.advance(0.05, (T, 0.0))
        e.append(sum(b.energy()))
        tops.append(b.v[-1])
    e = np.array(e)
    assert np.all(np.diff(e) <= 1e-9 * e[0])  # never gains energy
    assert e[-1] < 0.2 * e[0]
    # without drag nothing is lost
    b0 = BeamTendon(TendonProperties(CD=0.0, n_segments=50))
    b0.set_state(b0.static_shape(5.0, T), top_force=(T, 0.0))
    for _ in range(1200):
        b0.advance(0.05, (T, 0.0))
    assert sum(b0.energy()) == pytest.approx(e[0], rel=1e-9)


def test_step_compliance_is_the_derivative_of_the_step():
    T = 5.3303e7
    props = TendonProperties(CD=1.0, n_segments=40)
    b = BeamTendon(props)
    b.set_state(b.static_shape(3.0, T), v_t=0.1 * np.sin(np.arange(40)), top_force=(T, 2e4))
    kin = NodeKinematics(np.full(40, 0.5), np.full(40, 0.1), np.full(40, 0.2), np.zeros(40))
    s0 = b.get_state()
    H, f0 = 0.05, np.array([T, 2e4])
    c = b.advance(H, f0, kin)
    for j, df in ((0, 1e3), (1, 50.0)):
        out = []
        for sign in (+1, -1):
            b.restore(s0)
            f = f0.copy()
            f[j] += sign * df
            b.advance(H, f, kin)
            out.append(np.concatenate([b.top_position, b.top_velocity]))
        fd = (out[0] - out[1]) / (2 * df)
        np.testing.assert_allclose(c.position[:, j], fd[:2], rtol=1e-4, atol=1e-16)
        np.testing.assert_allclose(c.velocity[:, j], fd[2:], rtol=1e-4, atol=1e-15)


def test_compliance_tends_to_impedance_estimate():
    """Over a short step the top moves like the end of a taut string, which radiates a wave: its
    impedance is sqrt(T m), so dv/df ~ 1/sqrt(T m) (docs/coupling.md, "The loop gain of an explicit exchange")."""
    T = 5.3303e7
    b = BeamTendon(TendonProperties(CD=0.0, n_segments=400, max_substep=0.0005))
    c = b.advance(0.05, (T, 0.0))
    Z = math.sqrt(T * b.props.mass_per_length)
    assert c.velocity[1, 1] == pytest.approx(1 / Z, rel=0.1)


def test_slack_tendon_stops_with_time_height_and_value():
    b = BeamTendon(TendonProperties())
    b.t = 12.5
    with pytest.raises(ModelAssumptionError) as err:
        b.advance(0.05, (-1.0e6, 0.0))
    msg = str(err.value)
    assert "t = 12.5 s" in msg and "slack" in msg and "height" in msg and "-1e+06" in msg


def test_bad_properties_refused():
    with pytest.raises(ParameterError, match="inner_diameter"):
        TendonProperties(inner_diameter=0.7)
    with pytest.raises(ParameterError, match="n_segments"):
        TendonProperties(n_segments=1)


def test_wave_loads_push_the_tendon_downstream():
    """A steady uniform current U: static-like drift toward +y, drag CD rho D/2 U^2 per length."""
    T = 5.3303e7
    b = BeamTendon(TendonProperties(n_segments=50))
    U = 1.0
    kin = NodeKinematics(np.full(50, U), np.zeros(50), np.zeros(50), np.zeros(50))
    for _ in range(2000):  # 100 s: drag damps the transient
        b.advance(0.05, (T, 0.0), kin)
        # hold the top: feed back a stiff spring to emulate a fixed hinge
    w = 0.5 * 1.0 * 1025 * b.props.outer_diameter * U**2
    # top is free (zero lateral force): the whole tendon leans; its mid-height drift is positive
    assert b.displacement_at(235.0) > 0
    # With the top free, lateral equilibrium needs the tension's lateral component at the anchor to
    # carry the whole drag: Te(0) v_x(0) = w L (approximately, small slope and slow drift)
    slope0 = b.v[0] / b.ds
    assert b.effective_tension(T)[0] * slope0 == pytest.approx(w * b.props.length, rel=0.02)
