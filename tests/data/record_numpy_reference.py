"""Record inputs and outputs of the physics' public step functions, for the kernel regression tests.

``tests/data/numpy_reference.npz`` was made by running this script on the numpy implementation
(commit recorded in the file, before the numba kernels), from the top of that checkout:

    python tests/data/record_numpy_reference.py tests/data/numpy_reference.npz

It drives the hull (each hinge mode), the beam tendon and the wave field through a short stretch
of an Hs 9 m sea from states met in a Case 1 / Case 2 run, and stores every step's inputs and
results. ``tests/test_kernels_reference.py`` replays the inputs on the present code.
"""
import subprocess
import sys

import numpy as np

from fmus.hull.column_loads import StripKinematics
from fmus.hull.equilibrium import stable_equilibrium
from fmus.hull.pitch_dynamics import RigidHull, SeaAtHull
from fmus.hull.properties import HullProperties
from fmus.tendon.beam import BeamTendon
from fmus.common.fluid_kinematics import NodeKinematics
from fmus.tendon.properties import TendonProperties
from fmus.waves.wave_field import WaveField, make_spectrum

H = 0.05
STEPS = 40


def sea():
    return WaveField(make_spectrum("pierson-moskowitz", 9.0), n_components=200, seed=3, ramp_time=0.0)


def record_waves(out):
    wf = sea()
    x = np.concatenate([470.0 * np.arange(1, 51) / 50, 470.0 + (np.arange(10) + 0.5) * 3.0 * np.cos(0.01)])
    y = np.concatenate([np.zeros(50), 1.5 + (np.arange(10) + 0.5) * 3.0 * np.sin(0.01)])
    t = 31.7
    k = wf.kinematics(x, y, t)
    out["waves_x"], out["waves_y"], out["waves_t"] = x, y, np.array(t)
    out["waves_u"], out["waves_w"], out["waves_du"], out["waves_dw"] = k.u, k.w, k.du, k.dw
    out["waves_eta"] = np.array([float(wf.elevation(0.0, t)), float(wf.elevation_rate(0.0, t))])


def record_hull(out, case, mass, jcm, mode):
    p = HullProperties(mass=mass, inertia_cm=jcm, added_mass="none")
    eq = stable_equilibrium(p, 470.0)
    hull = RigidHull(p, 470.0, 0.0, eq.pitch, hinge=mode)
    wf = sea()
    rows = {k: [] for k in ("q", "qd", "qdd", "u", "w", "du", "dw", "eta", "force", "end",
                            "q1", "qd1", "qdd1", "reaction", "impedance", "cx", "cv")}
    rng = np.random.default_rng(5)
    y_end, vy = 0.0, 0.0
    prev = None
    for n in range(STEPS):
        t = 20.0 + n * H
        sx, sy = hull.strip_positions()
        k = wf.kinematics(sx, sy, t)
        du, dw = k.du, k.dw
        rates = (None, None) if prev is None else ((du - prev[0]) / H, (dw - prev[1]) / H)
        kin = StripKinematics(k.u, k.w, du, dw, *rates)
        eta, eta_rate = float(wf.elevation(0.0, t)), float(wf.elevation_rate(0.0, t))
        vy = 0.9 * vy + 0.3 * rng.standard_normal()
        y_end = y_end + vy * H
        end = np.array([470.0 - 1e-4 * y_end**2, y_end, -2e-4 * y_end * vy, vy])
        if mode == "free":   # the force a hinge on the path would give, a little off
            # one step each from a fresh state near the path (a free hull drifts off any path)
            hull = RigidHull(p, end[0], end[1], eq.pitch + 0.01 * rng.standard_normal(), hinge="free")
            hull.qd = np.array([end[2], end[3], 0.01 * rng.standard_normal()])
            T = hull.tension_demand(eta, kin)
            force = np.array([T, T * hull.q[1] / 470.0])
        else:
            force = np.array([eq.tension * (1 + 0.01 * rng.standard_normal()), 2e4 * rng.standard_normal()])
        rows["q"].append(hull.q.copy()); rows["qd"].append(hull.qd.copy()); rows["qdd"].append(hull.qdd.copy())
        for f in ("u", "w", "du", "dw"):
            rows[f].append(np.array(getattr(k, f)))
        rows["eta"].append(np.array([eta, eta_rate]))
        rows["force"].append(force); rows["end"].append(end)
        c = hull.advance(H, force, SeaAtHull(eta, eta_rate, kin), end)
        prev = (du, dw)
        rows["q1"].append(hull.q.copy()); rows["qd1"].append(hull.qd.copy()); rows["qdd1"].append(hull.qdd.copy())
        rows["reaction"].append(hull.reaction.copy()); rows["impedance"].append(hull.impedance.copy())
        rows["cx"].append(c.position.copy()); rows["cv"].append(c.velocity.copy())
    for k, v in rows.items():
        out[f"hull_{case}_{mode}_{k}"] = np.array(v)


def record_tendon(out, n_nodes):
    tp = TendonProperties(n_segments=n_nodes)
    beam = BeamTendon(tp, top_tension=5.33e7)
    beam.set_state(beam.static_shape(3.0, 5.33e7), top_force=(5.33e7, 0.0))
    wf = sea()
    rng = np.random.default_rng(7)
    rows = {k: [] for k in ("v", "vt", "vtt", "u", "w", "du", "dw", "ddu", "ddw", "force",
                            "v1", "vt1", "vtt1", "cx", "cv")}
    prev = None
    for n in range(STEPS):
        t = 20.0 + n * H
        k = wf.kinematics(beam.s, np.zeros(beam.N), t)
        ddu = np.zeros(beam.N) if prev is None else (k.du - prev[0]) / H
        ddw = np.zeros(beam.N) if prev is None else (k.dw - prev[1]) / H
        kin = NodeKinematics(k.u, k.w, k.du, k.dw, ddu, ddw)
        force = np.array([5.33e7 * (1 + 0.01 * rng.standard_normal()), 1e5 * rng.standard_normal()])
        for f, val in (("v", beam.v), ("vt", beam.v_t), ("vtt", beam.v_tt), ("u", k.u), ("w", k.w),
                       ("du", k.du), ("dw", k.dw), ("ddu", ddu), ("ddw", ddw), ("force", force)):
            rows[f].append(np.array(val, dtype=float))
        c = beam.advance(H, force, kin)
        prev = (k.du, k.dw)
        for f, val in (("v1", beam.v), ("vt1", beam.v_t), ("vtt1", beam.v_tt), ("cx", c.position),
                       ("cv", c.velocity)):
            rows[f].append(np.array(val, dtype=float))
    for k, v in rows.items():
        out[f"tendon{n_nodes}_{k}"] = np.array(v)


def main(path):
    out = {}
    record_waves(out)
    for case, (m, j) in {"case1": (453.0, 171.0), "case2": (4.53e6, 1.71e6)}.items():
        # the free light hull pitches about its centre of mass at thousands of rad/s: no 0.05 s step
        for mode in ("prescribed", "fixed") + (("free",) if case == "case2" else ()):
            record_hull(out, case, m, j, mode)
    for n in (50, 100):
        record_tendon(out, n)
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    out["commit"] = np.array(commit)
    np.savez_compressed(path, **out)
    print(f"wrote {path}: {len(out)} arrays from commit {commit}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "tests/data/numpy_reference.npz")
