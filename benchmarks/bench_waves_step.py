"""Cost of one waves FMU step, and how it grows with stations and components.

Run:  python benchmarks/bench_waves_step.py

A step is what a master does each macro step: doStep, then one getReal of
every output (eta and u, w, du, dw at each station). Times are medians of
repeated blocks, in microseconds; the physics call alone is timed beside
the FMU in the same run, so the FMI overhead reads as a ratio.
"""
import statistics
import sys
import tempfile
import time

import numpy as np

from fmus.waves.spectra import PiersonMoskowitz
from fmus.waves.wave_field import WaveField
from orchestrator.app.build import BuildConfig, build_all
from orchestrator.engine.slave import Slave


def median_us(fn, n=200, blocks=7):
    samples = []
    for _ in range(blocks):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        samples.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(samples)


def fmu_step_cost(fmu_path, n_stations, n_components):
    s = Slave(fmu_path, "bench")
    try:
        s.initialize(0.0, dict(Hs=9.0, n_components=n_components))
        names = ["eta"] + [f"station[{i}].{f}" for i in range(1, n_stations + 1) for f in ("u", "w", "du", "dw")]
        vr = s.vrs(names)
        t = [0.0]

        def step():
            s.do_step(t[0], 0.05)
            s.get_real(vr)
            t[0] += 0.05
        return median_us(step)
    finally:
        s.close()


def physics_cost(n_stations, n_components):
    wf = WaveField(PiersonMoskowitz(9.0), n_components=n_components)
    x = 500.0 * (np.arange(n_stations) + 0.5) / n_stations
    y = np.zeros(n_stations)
    t = [0.0]

    def step():
        wf.kinematics(x, y, t[0])
        wf.elevation(0.0, t[0])
        t[0] += 0.05
    return median_us(step)


def main():
    with tempfile.TemporaryDirectory() as tmp:
        rows = []
        for n_st in (15, 60, 240):
            cfg = BuildConfig(tendon_nodes=n_st - 10, hull_strips=10)
            path = build_all(f"{tmp}/{n_st}", cfg, only={"waves"}, log=lambda *_: None)["waves"]
            for n_c in ((50, 200, 800) if n_st == 60 else (200,)):
                rows.append((n_st, n_c, fmu_step_cost(path, n_st, n_c), physics_cost(n_st, n_c)))
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}")
    print(f"{'stations':>8} {'components':>10} {'FMU step [us]':>14} {'physics [us]':>13} {'FMU/physics':>12}")
    for n_st, n_c, fmu_us, phys_us in rows:
        print(f"{n_st:8d} {n_c:10d} {fmu_us:14.1f} {phys_us:13.1f} {fmu_us / phys_us:12.2f}")
    base = next(r for r in rows if r[0] == 60 and r[1] == 200)
    print(f"\nheadline: one waves FMU step, 60 stations x 200 components: {base[2]:.0f} us")
    for n_st, n_c, fmu_us, _ in rows:
        if (n_st, n_c) != (60, 200):
            print(f"  x{n_st / 60:<5g} stations, x{n_c / 200:<5g} components -> x{fmu_us / base[2]:.2f} time")


if __name__ == "__main__":
    main()
