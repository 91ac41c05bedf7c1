"""A coupling step whose residual stays above its tolerance is never accepted: the algorithm rolls both
bodies back and says so, and the master retries it halved, or stops naming the coupling.

The bodies are the two-mass oscillator of test_coupling_algorithms.py. With one corrector and an
impossible tolerance the motion/force Newton cannot converge: the report must say so and both
bodies must be back at the step's start, bit for bit. With enough correctors on a linear pair, one
Newton correction is exact (the impedance and compliance are exact), so the same step converges.
"""
import numpy as np
import pytest

from orchestrator.engine.coupling import Ijcsa, MotionForceNewton
from orchestrator.engine.cosimulation import CoSimulation
from orchestrator.app.runner import fmu_paths
from orchestrator.app.scenario import load_scenario
from test_coupling_algorithms import X0, MassWithCouplingSpring, SpringMass


def _pair():
    a = MassWithCouplingSpring(X0[:, 0], X0[:, 1], X0[:, 2], X0[:, 3])
    b = SpringMass(X0[:, 2], X0[:, 3])
    return a, b


def test_unconverged_motion_force_step_is_rolled_back_and_reported():
    a, b = _pair()
    algo = MotionForceNewton(a, b, np.zeros(2), iterations=1, rel_tol=1e-300)
    before = (a.save(), b.save())
    rep = algo.step(0.0, 0.05)
    assert not rep.converged
    assert rep.residual > rep.tolerance
    np.testing.assert_array_equal(a.save()[0], before[0][0])
    np.testing.assert_array_equal(b.save(), before[1])
    assert algo.steps == 0            # nothing accepted: the force history is unchanged


def test_converged_step_is_accepted():
    a, b = _pair()
    algo = MotionForceNewton(a, b, np.zeros(2), iterations=5, rel_tol=1e-9)
    rep = algo.step(0.0, 0.05)
    assert rep.converged and rep.residual <= rep.tolerance
    assert algo.steps == 1


def test_unconverged_force_force_step_is_rolled_back():
    a, b = SpringMass(X0[:, 0], X0[:, 1]), SpringMass(X0[:, 2], X0[:, 3])
    algo = Ijcsa(a, b, np.zeros(2), iterations=0, tol=1e-300)
    before = (a.save(), b.save())
    rep = algo.step(0.0, 0.05)
    assert not rep.converged
    np.testing.assert_array_equal(a.save(), before[0])
    np.testing.assert_array_equal(b.save(), before[1])


def test_a_body_error_rolls_both_back():
    a, b = _pair()
    algo = MotionForceNewton(a, b, np.zeros(2), iterations=5, rel_tol=1e-9)
    before = b.save()

    def fail(*args):
        raise RuntimeError("hull step failed")
    a.step_motion = fail
    with pytest.raises(RuntimeError):
        algo.step(0.0, 0.05)
    np.testing.assert_array_equal(b.save(), before)


def test_master_halves_a_step_that_does_not_converge(fmu_dir):
    """One corrector cannot reach a 1e-9 relative force residual on Case 1's light hull (no added mass,
    the first rounds' inertia force: CM 2 times the volume factor)
    at 0.05 s, but the halved steps (a smaller step: a smaller predictor error) can: the run completes,
    and the diagnostics count the retries and the smallest step."""
    sc = load_scenario("case1").with_overrides(
        {"hull": {"added_mass": "none", "CM": 0.5},
         "run": {"duration": 2.0, "coupling_iterations": 1, "coupling_rel_tol": 1e-9, "coupling_max_halvings": 6}})
    res = CoSimulation(sc, fmu_paths(fmu_dir, "beam"), None, progress=False).run()
    assert res.status == "completed", res.message
    d = res.diagnostics
    assert d["retried_steps"] > 0
    assert d["smallest_step_s"] < 0.05
    assert d["max_coupling_residual"] <= 1e-9 * 6e7    # every accepted step within its tolerance


def test_master_stops_naming_the_coupling_when_halving_is_not_enough(fmu_dir):
    sc = load_scenario("case1").with_overrides(
        {"run": {"duration": 2.0, "coupling_iterations": 1, "coupling_rel_tol": 1e-15, "coupling_max_halvings": 1}})
    res = CoSimulation(sc, fmu_paths(fmu_dir, "beam"), None, progress=False).run()
    assert res.status == "failed"
    assert "coupling (newton-motion-force) did not converge" in res.message
    assert "residual" in res.message
    assert res.end_time < 2.0
