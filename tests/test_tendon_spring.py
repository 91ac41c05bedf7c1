"""The massless spring tendon: the pendulum, exactly."""
import math

import numpy as np
import pytest

from fmus.common.checks import ModelAssumptionError
from fmus.tendon.spring import SpringTendon


@pytest.mark.parametrize("surge", [0.0, 1.0, 10.0, 60.0])
def test_pendulum_restoring_force_and_setdown_exact(surge):
    L, Tx = 470.0, 5.3303e7
    s = SpringTendon(L)
    fy = s.restoring_force(surge, Tx)
    assert fy == pytest.approx(Tx * surge / math.sqrt(L**2 - surge**2), rel=1e-15)
    s.advance(0.05, (Tx, fy))
    assert s.top_position[1] == pytest.approx(surge, rel=1e-14, abs=1e-12)
    assert s.setdown == pytest.approx(L - math.sqrt(L**2 - surge**2), rel=1e-12, abs=1e-12)
    # the chord keeps its length: inextensible
    assert math.hypot(*s.top_position) == pytest.approx(L, rel=1e-15)
    # small-offset stiffness T / l
    if surge == 1.0:
        assert fy / surge == pytest.approx(Tx / L, rel=1e-5)


def test_elastic_spring_stretches_by_T_over_EA():
    s = SpringTendon(470.0, EA=4.0e9)
    s.advance(0.05, (5.0e7, 0.0))
    assert s.top_position[0] == pytest.approx(470.0 * (1 + 5.0e7 / 4.0e9), rel=1e-15)


def test_velocity_is_position_change_over_step_and_compliance_is_derivative():
    s = SpringTendon(470.0, EA=4.0e9)
    s.advance(0.05, (5.0e7, 1.0e5))
    x0 = s.top_position
    st = s.get_state()
    f = np.array([5.1e7, 3.0e5])
    c = s.advance(0.1, f)
    np.testing.assert_allclose(s.top_velocity, (s.top_position - x0) / 0.1, rtol=1e-14)
    for j, df in ((0, 1e2), (1, 1e1)):
        out = []
        for sign in (1, -1):
            s.restore(st)
            g = f.copy()
            g[j] += sign * df
            s.advance(0.1, g)
            out.append(s.top_position)
        np.testing.assert_allclose(c.position[:, j], (out[0] - out[1]) / (2 * df), rtol=1e-6, atol=1e-18)
        np.testing.assert_allclose(c.velocity[:, j], c.position[:, j] / 0.1, rtol=1e-15)


def test_spring_refuses_compression():
    s = SpringTendon()
    with pytest.raises(ModelAssumptionError, match="slack"):
        s.advance(0.05, (-1.0, 0.0))


def test_nodes_lie_on_the_chord():
    s = SpringTendon(470.0, n_nodes=10)
    s.place(20.0, 5.0e7)
    np.testing.assert_allclose(s.v / s.node_heights(), 20.0 / s.top_position[0], rtol=1e-14)
    assert s.displacement_at(282.0) == pytest.approx(282.0 * 20.0 / s.top_position[0], rel=1e-14)


# ------------------------------------------------------------------ the elastic spring's rest state
EA = 4.0e9      # N: the paper's tendon section in steel is 4.1e9


def test_the_elastic_springs_rest_state_is_consistent_and_its_modes_match_closed_forms():
    """``tendon.length`` is the spring's unstretched length: at rest the hinge sits where the chord
    l (1 + T / EA) carries the tension T the hull pulls with at that height (no jump at the start). About
    that state the modes are, independently of the kernels' differentiation: heave at
    sqrt((EA / l + rho g f_V A) / M) for the upright Case 1 (no vertical added mass on the upright
    column), and the pendulum surge and pitch from the 2 x 2 problem of the hull's mass matrix (its
    added mass on the full section) with stiffness diag(T / X, k_phi(X)); each within 0.5 %."""
    import math

    from fmus.hull.equilibrium import pitch_stiffness, stable_equilibrium
    from orchestrator.app.scenario import load_scenario
    from orchestrator.reference.modes import natural_modes, spring_rest_height
    sc = load_scenario("case1").with_overrides({"tendon": {"model": "spring", "EA": EA}})
    hp = sc.hull_properties()
    X = spring_rest_height(hp, 470.0, EA)
    T = stable_equilibrium(hp, X).tension
    assert X == pytest.approx(470.0 * (1 + T / EA), rel=1e-12)
    res = natural_modes(sc, 10)
    assert res.equilibrium_tension_N == pytest.approx(T, rel=1e-12)
    heave = next(m for m in res.modes if m.label == "hull heave")
    k = EA / 470.0 + hp.water_density * hp.g * hp.volume_factor * hp.section_area
    assert heave.frequency_hz == pytest.approx(math.sqrt(k / hp.mass) / (2 * math.pi), rel=5e-3)
    L, ma, a = 500.0 - X, hp.added_mass_per_length, hp.cm_height
    M = np.array([[hp.mass + ma * L, hp.mass * a + ma * L * L / 2],
                  [hp.mass * a + ma * L * L / 2, hp.inertia_hinge + ma * L ** 3 / 3]])
    K = np.diag([T / X, pitch_stiffness(hp, X)])
    w = np.sqrt(np.sort(np.real(np.linalg.eigvals(np.linalg.solve(M, K))))) / (2 * math.pi)
    assert res.dominant("surge").frequency_hz == pytest.approx(w[0], rel=5e-3)
    assert res.dominant("pitch").frequency_hz == pytest.approx(w[1], rel=5e-3)
    labels = [m.label for m in res.modes]
    assert labels.count("hull heave") == 1 and labels.count("pendulum surge") == 1


@pytest.mark.slow
def test_a_calm_run_on_the_elastic_spring_holds_its_rest_state(built_fmus, tmp_path):
    """60 s in still water from rest on the elastic spring (EA = 4e9 N): the tension and the hinge height
    stay where they started to 1e-6 (the previous start took the unstretched length as the chord and
    rang: 42.05 -> 45.6 -> 44.0 MN in the first second)."""
    from orchestrator.app.runner import run_scenario
    from orchestrator.app.scenario import load_scenario
    sc = load_scenario("case1").with_overrides({"tendon": {"model": "spring", "EA": EA},
                                                "run": {"forcing": "none", "duration": 60.0}})
    res = run_scenario(sc, tmp_path / "ea", fmu_dir=built_fmus["waves"].parent, progress=False)
    assert res.status == "completed", res.message
    d = np.genfromtxt(tmp_path / "ea" / "timeseries.csv", delimiter=",", names=True)
    T, x = d["top_tension_N"], d["hull_heave_m"]
    assert np.max(np.abs(T - T[0])) <= 1e-6 * T[0]
    assert np.max(np.abs(x - x[0])) <= 1e-6 * 470.0
    assert T[0] < 5.0e7 and x[0] > 5.0                 # stretched: the hull rose and lost buoyancy
