"""Cost of one tendon macro step (0.05 s) for 25, 50, 100 and 200 nodes, and the real-time factor.

Run:  python benchmarks/bench_tendon_step.py

Each macro step holds the top force and the fluid kinematics of a random
sea (Hs 9 m) at the nodes; drag on (CD = 1). Timed both through the FMU
(setReal of the inputs, doStep, getReal of the interface outputs) and on the
physics object directly, in the same run.
"""
import statistics
import sys
import tempfile
import time

import numpy as np

from fmus.tendon.beam import BeamTendon
from fmus.common.fluid_kinematics import NodeKinematics
from fmus.tendon.properties import TendonProperties
from fmus.waves.spectra import PiersonMoskowitz
from fmus.waves.wave_field import WaveField
from orchestrator.app.build import BuildConfig, build_all
from orchestrator.engine.slave import Slave

H = 0.05
T = 5.3303e7
STEPS = 200


def sea_at_nodes(n):
    wf = WaveField(PiersonMoskowitz(9.0))
    x = 470.0 * np.arange(1, n + 1) / n
    return [wf.kinematics(x, np.zeros(n), k * H) for k in range(STEPS)]


def physics_us(n, kins):
    b = BeamTendon(TendonProperties(n_segments=n), T)
    samples = []
    for _ in range(3):
        t0 = time.perf_counter()
        for k, kin in enumerate(kins):
            b.advance(H, (T, 1e5 * np.sin(0.1 * k)), NodeKinematics(kin.u, kin.w, kin.du, kin.dw))
        samples.append((time.perf_counter() - t0) / len(kins) * 1e6)
    return statistics.median(samples)


def fmu_us(path, n, kins):
    with Slave(path, "bench") as s:
        s.initialize(0.0, inputs=dict(hinge_fx=T))
        vin = s.vrs(["hinge_fx", "hinge_fy"] + [f"node[{i}].{f}" for f in ("u", "w", "du", "dw")
                                                for i in range(1, n + 1)])
        vout = s.vrs(["hinge_x", "hinge_y", "hinge_vx", "hinge_vy", "probe_y"]
                     + [f"d{a}_df{b}" for a in ("x", "y", "vx", "vy") for b in ("x", "y")])
        samples = []
        t = 0.0
        for _ in range(3):
            t0 = time.perf_counter()
            for k, kin in enumerate(kins):
                s.set_real(vin, np.concatenate([[T, 1e5 * np.sin(0.1 * k)], kin.u, kin.w, kin.du, kin.dw]))
                s.do_step(t, H)
                s.get_real(vout)
                t += H
            samples.append((time.perf_counter() - t0) / len(kins) * 1e6)
        return statistics.median(samples)


def main():
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}; macro step {H} s, "
          f"max_substep {TendonProperties().max_substep} s, CD = 1, Hs = 9 m sea at the nodes")
    print(f"{'nodes':>6} {'FMU step [us]':>14} {'physics [us]':>13} {'FMU/physics':>12} {'sim s / wall s (FMU)':>21}")
    with tempfile.TemporaryDirectory() as tmp:
        for n in (25, 50, 100, 200):
            path = build_all(f"{tmp}/{n}", BuildConfig(tendon_nodes=n), only={"beam"}, log=lambda *_: None)["beam"]
            kins = sea_at_nodes(n)
            f, p = fmu_us(path, n, kins), physics_us(n, kins)
            print(f"{n:6d} {f:14.0f} {p:13.0f} {f / p:12.2f} {H / (f * 1e-6):21.1f}")


if __name__ == "__main__":
    main()
