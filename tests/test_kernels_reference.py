"""The compiled kernels against the numpy implementation they replaced, on recorded inputs.

``tests/data/numpy_reference.npz`` holds inputs and results of the numpy code (its commit is in the
file; ``tests/data/record_numpy_reference.py`` made it). Each step here is replayed from the recorded
state and inputs, so errors do not accumulate.

Tolerances. The hull's Newton iteration stops at a relative update of 1e-10, so two correct
implementations agree to about that in the accelerations; positions and velocities, integrated over
one 0.05 s step, to far less. The numpy code used a forward-difference stiffness (steps 1e-5 m and
1e-7 rad, first order) where the kernel has the analytic one: it changes the Newton path only, but
the step's sensitivities (impedance, compliance) take the stiffness directly, so they agree to the
difference-quotient error, about 1e-5 relative (checked below against the analytic tangent's own
finite-difference test in test_hull_physics.py). The tendon and waves kernels do the same
arithmetic in another order (sums, a banded LU without pivoting on an SPD matrix): 1e-12.
"""
from pathlib import Path

import numpy as np
import pytest

from fmus.hull.column_loads import StripKinematics
from fmus.hull.pitch_dynamics import RigidHull, SeaAtHull
from fmus.hull.properties import HullProperties
from fmus.tendon.beam import BeamTendon
from fmus.common.fluid_kinematics import NodeKinematics
from fmus.tendon.properties import TendonProperties
from fmus.waves.wave_field import WaveField, make_spectrum

REF = np.load(Path(__file__).parent / "data" / "numpy_reference.npz")
H = 0.05
CASES = {"case1": (453.0, 171.0), "case2": (4.53e6, 1.71e6)}
# The hull as recorded, before the added mass was on: the column's Morison inertia force times the
# volume factor (CM 2 x 0.25), no added mass, equal strips
FIRST_ROUND_CM = 2.0 * 0.25


def _rel(a, b):
    """Largest difference relative to the largest magnitude of the reference."""
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


@pytest.mark.parametrize("case,mode", [("case1", "prescribed"), ("case1", "fixed"), ("case2", "prescribed"),
                                       ("case2", "fixed"), ("case2", "free")])
def test_hull_step_replays_numpy_results(case, mode):
    m, j = CASES[case]
    p = HullProperties(mass=m, inertia_cm=j, added_mass="none", strip_rule="midpoint", CM=FIRST_ROUND_CM)
    g = {k[len(f"hull_{case}_{mode}_"):]: REF[k] for k in REF.files if k.startswith(f"hull_{case}_{mode}_")}
    worst = {k: 0.0 for k in ("q1", "qd1", "qdd1", "reaction", "impedance", "cx", "cv")}
    for n in range(len(g["q"])):
        hull = RigidHull(p, *g["q"][n], hinge=mode)
        hull.qd, hull.qdd = g["qd"][n].copy(), g["qdd"][n].copy()
        rates = (None, None) if n == 0 else ((g["du"][n] - g["du"][n - 1]) / H, (g["dw"][n] - g["dw"][n - 1]) / H)
        kin = StripKinematics(g["u"][n], g["w"][n], g["du"][n], g["dw"][n], *rates)
        c = hull.advance(H, g["force"][n], SeaAtHull(*g["eta"][n], kin), g["end"][n])
        got = {"q1": hull.q, "qd1": hull.qd, "qdd1": hull.qdd, "reaction": hull.reaction,
               "impedance": hull.impedance, "cx": c.position, "cv": c.velocity}
        for k, v in got.items():
            if np.max(np.abs(g[k][n])) > 0:
                worst[k] = max(worst[k], _rel(v, g[k][n]))
    # the state and the hinge force: the Newton tolerance
    assert worst["q1"] < 1e-12 and worst["qd1"] < 1e-9 and worst["qdd1"] < 1e-7, worst
    assert worst["reaction"] < 1e-8, worst
    # the sensitivities: the old code took its (finite-difference) stiffness at the macro step's start
    # for every substep, the kernel the analytic one at each substep's end state; both are within
    # 2e-3 of the true derivative (test_hull_impedance_is_the_derivative_of_the_step), and so
    # within a few 1e-3 of each other, up to 2 % in the smallest entries of the worst step
    for k in ("impedance", "cx", "cv"):
        assert worst[k] < 3e-2, (k, worst)


@pytest.mark.parametrize("case", ["case1", "case2"])
def test_hull_impedance_is_the_derivative_of_the_step(case):
    """The prescribed hull's impedance against central differences of its step-average reaction in
    the end state. What the tangent leaves out (the mass matrix's change with the pitch times the
    acceleration) is below 2e-3 of the largest entry."""
    m, j = CASES[case]
    p = HullProperties(mass=m, inertia_cm=j, added_mass="none", strip_rule="midpoint", CM=FIRST_ROUND_CM)
    g = {k[len(f"hull_{case}_prescribed_"):]: REF[k] for k in REF.files if k.startswith(f"hull_{case}_prescribed_")}
    for n in (5, 20, 39):
        def run(end):
            hull = RigidHull(p, *g["q"][n], hinge="prescribed")
            hull.qd, hull.qdd = g["qd"][n].copy(), g["qdd"][n].copy()
            kin = StripKinematics(g["u"][n], g["w"][n], g["du"][n], g["dw"][n],
                                  (g["du"][n] - g["du"][n - 1]) / H, (g["dw"][n] - g["dw"][n - 1]) / H)
            hull.advance(H, g["force"][n], SeaAtHull(*g["eta"][n], kin), end)
            return hull
        Z = run(g["end"][n]).impedance
        fd = np.zeros((2, 4))
        for k, h in enumerate((1e-6, 1e-6, 1e-5, 1e-5)):
            e = g["end"][n].copy()
            e[k] += h
            a = run(e).reaction
            e[k] -= 2 * h
            fd[:, k] = (a - run(e).reaction) / (2 * h)
        assert np.max(np.abs(Z - fd)) < 2e-3 * np.max(np.abs(fd)), (n, Z, fd)


@pytest.mark.parametrize("n_nodes", [50, 100])
def test_tendon_step_replays_numpy_results(n_nodes):
    g = {k[len(f"tendon{n_nodes}_"):]: REF[k] for k in REF.files if k.startswith(f"tendon{n_nodes}_")}
    beam = BeamTendon(TendonProperties(n_segments=n_nodes))
    worst = {k: 0.0 for k in ("v1", "vt1", "vtt1", "cx", "cv")}
    for n in range(len(g["v"])):
        beam.restore({"t": 0.0, "v": g["v"][n], "v_t": g["vt"][n], "v_tt": g["vtt"][n], "top_force": g["force"][n]})
        kin = NodeKinematics(g["u"][n], g["w"][n], g["du"][n], g["dw"][n], g["ddu"][n], g["ddw"][n])
        c = beam.advance(H, g["force"][n], kin)
        for k, v in (("v1", beam.v), ("vt1", beam.v_t), ("vtt1", beam.v_tt), ("cx", c.position),
                     ("cv", c.velocity)):
            worst[k] = max(worst[k], _rel(v, g[k][n]))
    assert max(worst.values()) < 1e-10, worst


def test_wave_kinematics_replay_numpy_results():
    wf = WaveField(make_spectrum("pierson-moskowitz", 9.0), n_components=200, seed=3, ramp_time=0.0)
    t = float(REF["waves_t"])
    k = wf.kinematics(REF["waves_x"], REF["waves_y"], t)
    for f in ("u", "w", "du", "dw"):
        assert _rel(getattr(k, f), REF[f"waves_{f}"]) < 1e-12, f
    assert float(wf.elevation(0.0, t)) == pytest.approx(float(REF["waves_eta"][0]), rel=1e-13)
    assert float(wf.elevation_rate(0.0, t)) == pytest.approx(float(REF["waves_eta"][1]), rel=1e-13)
