"""The steady current (fmus/waves/current.py): its profiles, the loads it puts on hull and tendon
against closed forms, and the coupled system's offset under it against the static equilibrium."""
from __future__ import annotations


import numpy as np
import pytest
from scipy.integrate import quad

from fmus.common.checks import ParameterError
from fmus.common.fluid_kinematics import NodeKinematics
from fmus.hull.column_loads import StripKinematics, strip_positions
from fmus.hull.hydrostatics import hydrostatics
from fmus.hull.pitch_dynamics import RigidHull
from fmus.hull.properties import HullProperties
from fmus.tendon.beam import BeamTendon
from fmus.tendon.properties import TendonProperties
from fmus.waves.current import CurrentProfile, parse_table
from fmus.waves.sea_parameters import SEA_PARAMETERS, make_wave_field

SEA = {p.name: p.default for p in SEA_PARAMETERS}


def sea(**kw):
    return make_wave_field({**SEA, **kw})


def test_profiles_against_their_formulas():
    x = np.array([0.0, 100.0, 250.0, 400.0, 500.0])      # heights above the sea floor, d = 500 m
    z = 500.0 - x
    np.testing.assert_allclose(CurrentProfile(1, 0.8).speed_at(x), 0.8)
    np.testing.assert_allclose(CurrentProfile(2, 1.0, 0.2).speed_at(x), 1.0 + (0.2 - 1.0) * z / 500.0)
    np.testing.assert_allclose(CurrentProfile(3, 1.2, exponent=1 / 7).speed_at(x), 1.2 * (x / 500.0) ** (1 / 7))
    tab = CurrentProfile("table", table="0:1.0 100:0.5 400:0.1")
    # depths 500, 400 (at and beyond the table's end), 250 (between 100 and 400), 100, 0
    np.testing.assert_allclose(tab.speed_at(x), [0.1, 0.1, 0.5 + (0.1 - 0.5) * 150 / 300, 0.5, 1.0])
    assert CurrentProfile(0, 3.0).speed_at(x).tolist() == [0.0] * 5


def test_current_adds_to_the_waves_velocity_only_and_not_to_accelerations():
    """The waves with Wheeler stretching plus a uniform current: u is the waves' u plus the current at
    every wet station; w and the accelerations are the waves' alone."""
    x = np.linspace(5.0, 499.0, 40)
    y = np.linspace(-20, 20, 40)
    t = np.full(40, 37.0)
    waves = sea(Hs=6.0, seed=4)
    both = sea(Hs=6.0, seed=4, current_profile=1, current_speed=0.7)
    a, b = waves.kinematics(x, y, t), both.kinematics(x, y, t)
    np.testing.assert_allclose(b.u, a.u + 0.7, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(b.w, a.w)
    np.testing.assert_array_equal(b.du, a.du)
    # above the crests, dry: nothing
    dry = both.kinematics(np.array([530.0]), np.array([0.0]), np.array([37.0]))
    assert dry.u[0] == 0.0
    # calm water: the current alone
    calm = sea(Hs=0.0, current_profile=1, current_speed=0.7).kinematics(x, y, t)
    np.testing.assert_allclose(calm.u, 0.7)


def test_bad_current_input_names_the_parameter():
    with pytest.raises(ParameterError, match="current_table"):
        parse_table("0:1 bad 2")
    with pytest.raises(ParameterError, match="current_table"):
        parse_table("100:1 50:2")
    with pytest.raises(ParameterError, match="current_profile"):
        CurrentProfile("tidal")
    with pytest.raises(ParameterError, match="current_speed"):
        CurrentProfile(1, float("nan"))


def test_uniform_current_on_the_upright_column_against_closed_form_drag():
    """F = rho CD D U^2 L_HS / 2 on the upright column at rest, and its moment about the hinge
    rho CD D U^2 L_HS^2 / 4: the current through the sea model and the hull's Morison strips."""
    U = 1.3
    p = HullProperties(CM=0.0, added_mass="none")
    hull = RigidHull(p, 470.0, 0.0, 0.0, hinge="fixed")
    L = hydrostatics(p, 470.0, 0.0).submerged_length
    sx, sy = strip_positions(hull.q, p.n_strips, L)
    k = sea(Hs=0.0, current_profile=1, current_speed=U).kinematics(sx, sy, np.zeros(p.n_strips))
    _, _, _, Qf = hull.forces(hull.q, np.zeros(3), 0.0, StripKinematics(k.u, k.w, k.du, k.dw))
    F = 0.5 * 1025.0 * 1.0 * 30.0 * U * U * L
    assert Qf[1] == pytest.approx(F, rel=1e-12)
    assert Qf[2] == pytest.approx(F * L / 2, rel=1e-12)
    assert Qf[0] == pytest.approx(0.0, abs=1e-9 * F)


def test_tendon_static_deflection_under_uniform_current_against_the_taut_string():
    """(T y')' = -f with T(s) = T_top + q (l - s) (the tendon's effective tension, q its net buoyancy per
    length), y(0) = y(l) = 0: y(s) = int_0^s (C - f sigma) / T(sigma) dsigma. The beam at the default 50
    segments, its drag from the sea model's current, within 1 % (bending adds about 0.3 %)."""
    U, T_top = 1.0, 5.33e7
    props = TendonProperties()
    b = BeamTendon(props)
    k = sea(Hs=0.0, current_profile=1, current_speed=U).kinematics(b.s, np.zeros(b.N), np.zeros(b.N))
    F, _ = b.fluid_loads(NodeKinematics(k.u, k.w, k.du, k.dw), 0.0, np.zeros(b.N), np.zeros(b.N))
    f = F[0] / b.load_length[0]
    assert f == pytest.approx(0.5 * 1025.0 * 1.0 * props.outer_diameter * U * U, rel=1e-12)
    v = b.static_deflection(F / b.load_length, T_top, top_fixed=True)
    l, q = props.length, props.net_buoyancy

    def T(s):
        return T_top + q * (l - s)

    C = quad(lambda s: f * s / T(s), 0, l)[0] / quad(lambda s: 1 / T(s), 0, l)[0]
    exact = np.array([quad(lambda s: (C - f * s) / T(s), 0, si)[0] for si in b.s])
    assert np.max(np.abs(v - exact)) < 0.01 * np.max(np.abs(exact))
    assert np.max(exact) > 0.1      # a deflection worth measuring: 0.16 m at mid-depth


def test_modes_and_monolithic_reference_take_the_current():
    from orchestrator.app.scenario import load_scenario
    from orchestrator.reference.modes import natural_modes
    from orchestrator.reference.monolithic import MonolithicTLP
    sc = load_scenario("case1-current")
    assert sc["waves"]["current_profile"] == 1 and sc["waves"]["current_speed"] > 0
    m = MonolithicTLP.from_scenario(sc.with_overrides({"waves": {"Hs": 0.0}}))
    z = m.static_equilibrium()
    assert z[m.N - 1] > 1.0                 # the current pushes the hull downstream
    res = natural_modes(sc)
    assert res.equilibrium_offset_m == pytest.approx(z[m.N - 1], rel=1e-6)
    calm = natural_modes(sc.with_overrides({"waves": {"current_profile": 0, "current_speed": 0.0}}))
    assert res.dominant("surge").frequency_hz != calm.dominant("surge").frequency_hz


@pytest.mark.slow
def test_mean_offset_of_a_run_in_current_without_waves_is_the_static_equilibrium(built_fmus, tmp_path):
    """The co-simulation starts at the still-water equilibrium; the current's drag moves the hull
    downstream and damps the swing; over the last 300 s of 800 the hull's surge is the static
    equilibrium's of the monolithic reference under the same current, to 1e-5 relative. (The column's
    added mass on the full section makes the swing a 0.011 Hz pendulum: it decays to 3e-4 by 300 s,
    to 4e-8 by 600 s.)"""
    from orchestrator.app.runner import run_scenario
    from orchestrator.app.scenario import load_scenario
    from orchestrator.reference.monolithic import MonolithicTLP
    sc = load_scenario("case1-current").with_overrides({"waves": {"Hs": 0.0}, "run": {"duration": 800.0}})
    res = run_scenario(sc, tmp_path / "run", fmu_dir=built_fmus["waves"].parent, progress=False)
    assert res.status == "completed", res.message
    d = np.genfromtxt(tmp_path / "run" / "timeseries.csv", delimiter=",", names=True)
    late = d["time_s"] >= 500.0
    m = MonolithicTLP.from_scenario(sc)
    z = m.static_equilibrium()
    assert np.mean(d["hull_surge_m"][late]) == pytest.approx(z[m.N - 1], rel=1e-5)
    assert np.mean(d["hull_pitch_rad"][late]) == pytest.approx(z[m.N], rel=1e-4)


def test_modes_under_a_current_report_the_currents_equilibrium():
    """Under a current `modes` gives the equilibrium it linearises about: the current's pitch, offset and
    top tension, those of the monolithic reference's static equilibrium under the current (the hull's
    vertical pull there), not the still water's."""
    from orchestrator.app.scenario import load_scenario
    from orchestrator.reference.modes import natural_modes
    from orchestrator.reference.monolithic import MonolithicTLP
    from fmus.hull.equilibrium import stable_equilibrium
    sc = load_scenario("case2").with_overrides({"waves": {"current_profile": "uniform", "current_speed": 1.0}})
    res = natural_modes(sc, 2)
    m = MonolithicTLP.from_scenario(sc.with_overrides({"waves": {"Hs": 0.0}}))
    z = m.static_equilibrium()
    zero = np.zeros(m.N + 1)
    q, _ = m.hull_coordinates(z[:m.N], z[m.N])
    node, strip, eta = m.sea(0.0, z[:m.N], q)
    T = float(m.residual(z, zero, zero, node, strip, eta)[1][4][0])
    assert res.equilibrium_pitch_rad == pytest.approx(z[m.N], rel=1e-9)
    assert res.equilibrium_offset_m == pytest.approx(z[m.N - 1], rel=1e-9)
    assert res.equilibrium_tension_N == pytest.approx(T, rel=1e-9)
    still = stable_equilibrium(sc.hull_properties(), 470.0)
    assert abs(res.equilibrium_tension_N / still.tension - 1) > 1e-3


@pytest.mark.parametrize("profile,key,value", [("uniform", "current_exponent", 0.3), ("uniform", "current_bottom_speed", 0.2),
                                               ("linear", "current_exponent", 0.3), ("power", "current_bottom_speed", 0.2),
                                               ("table", "current_speed", 1.0), ("none", "current_speed", 1.0),
                                               ("none", "current_table", "0:1 100:0")])
def test_a_current_key_its_profile_does_not_read_is_refused(profile, key, value):
    """Each profile reads its own keys (fmus/waves/sea_parameters.py, CURRENT_KEYS_OF): a power-law
    exponent beside a uniform current was accepted and ignored."""
    from orchestrator.app.scenario import ScenarioError, scenario_from_data
    from fmus.waves.current import CURRENT_PROFILES
    code = CURRENT_PROFILES.index(next(p for p in CURRENT_PROFILES if p.startswith(profile)))
    waves = {"current_profile": code, key: value}
    if code == 4 and key != "current_table":
        waves["current_table"] = "0:1 100:0"
    with pytest.raises(ScenarioError, match=rf"waves.{key} = .* is not used: allowed its default .* with "
                                            rf"current_profile = {code}, which does not read it"):
        scenario_from_data({"waves": waves})
