"""Speed of the co-simulation: simulated seconds per wall second, against the monolithic reference in
the same run, where the time goes, the compile time on first use, peak memory, and the tendon alone
against MoorDyn.

Run:  python benchmarks/bench_cosim.py [--duration 3600] [--cases case1,case2,spring,nodes100]
                                       [--three-hours] [--moordyn] [--compile] [--fmi-overhead]
                                       [--skip-monolithic]

- Each case is a ``tlp-cosim run`` of 1 hour of sea (``--duration``) with the FMUs built beforehand
  and the compiled kernels cached (the compile time is measured apart, ``--compile``): Case 1
  (default: waves on hull and tendon, Hs 9 m, beam tendon of 50 nodes, macro step 0.05 s), Case 2
  (Hs 2 m: at 3 m and above its hull floods), the spring tendon under Case 1, and Case 1 with 100 nodes.
- Where the time goes: the wall time inside each FMU's calls, split into its physics (the FMU's own
  ``physics_wall_time`` output) and the rest (FMI calls and the adapter), and the master's.
- The monolithic reference integrates the same physics at the same macro step, in the same process,
  right after; their ratio is taken in one run since these machines are noisy.
- ``--three-hours``: a 3-hour run of Case 1 in a child process, for its wall time and peak memory.
- ``--moordyn``: the tendon alone, 50 segments, 600 s: our beam FMU through FMI (top force held per
  0.05 s step, calm water) against MoorDyn v2 (``pip install moordyn``) with the top point moved
  along a path of the same period, at the largest internal step its explicit integrator takes.
- ``--fmi-overhead``: one FMI call of each kind of a macro step against the same Python call on the
  adapter: what pythonfmu's C++ wrapper and ctypes cost per call.
- ``--compile``: the first run after a change of the sources (an empty kernel cache) against the
  next, each a 1 s run in a child process: their difference is the compile time.
"""
import argparse
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from orchestrator.app.build import BuildConfig  # noqa: E402
from orchestrator.app.runner import ensure_fmus, fmu_paths, run_monolithic  # noqa: E402
from orchestrator.engine.cosimulation import CoSimulation  # noqa: E402
from orchestrator.app.scenario import load_scenario  # noqa: E402

CASES = {
    "case1": ("case1", {}),
    "case2": ("case2", {"waves": {"Hs": 2.0}}),
    "spring": ("case1", {"tendon": {"model": "spring"}}),
    "nodes100": ("case1", {"build": {"tendon_nodes": 100}}),
}


def _scenario(name, duration):
    preset, over = CASES[name]
    over = {**over, "run": {**over.get("run", {}), "duration": duration}}
    return load_scenario(preset).with_overrides(over)


def bench_case(name, duration, monolithic: bool, tmp: Path):
    sc = _scenario(name, duration)
    cfg = BuildConfig(sc["build"]["tendon_nodes"], sc["build"]["hull_strips"])
    d = ensure_fmus(cfg, ROOT / "build", log=lambda *_: None)
    paths = fmu_paths(d, sc["tendon"]["model"])
    # warm: FMUs extracted once and kernels loaded from the cache, as in any run after the first
    CoSimulation(sc.with_overrides({"run": {"duration": 1.0}}), paths, None, progress=False).run()
    t0 = time.perf_counter()
    co = CoSimulation(sc, paths, tmp / f"{name}_cosim", progress=False).run()
    wall = time.perf_counter() - t0
    t = co.timing
    print(f"\n[{name}] {duration:g} s of sea, {sc['build']['tendon_nodes']} nodes, {sc['tendon']['model']} tendon, "
          f"macro step {sc['run']['macro_step']} s, coupling {co.diagnostics.get('coupling_scheme')}: {co.status}")
    print(f"  co-simulation: wall {wall:.1f} s = {co.end_time / wall:.1f} simulated s per wall s")
    inside = 0.0
    for k in ("hull", "tendon", "waves"):
        tot, phys = t.get(k, 0.0), t.get(f"{k}_physics", 0.0)
        inside += tot
        print(f"  {k:7s} {tot:7.2f} s ({100 * tot / wall:4.1f} %): physics {phys:7.2f} s, FMI and adapter "
              f"{tot - phys:6.2f} s")
    print(f"  master  {t.get('master', 0.0):7.2f} s ({100 * t.get('master', 0.0) / wall:4.1f} %); set-up, "
          f"recording and the rest {wall - inside - t.get('master', 0.0):.2f} s")
    dg = co.diagnostics
    print(f"  corrector iterations per macro step {dg['corrector_iterations'] / max(dg['macro_steps'], 1):.2f}, "
          f"retried steps {dg.get('retried_steps', 0)}")
    if monolithic and sc["tendon"]["model"] == "beam":
        t0 = time.perf_counter()
        mo = run_monolithic(sc, tmp / f"{name}_mono", progress=False, dt=sc["run"]["macro_step"])
        wm = time.perf_counter() - t0
        print(f"  monolithic reference, same step: wall {wm:.1f} s = {mo.end_time / wm:.1f} simulated s per wall s "
              f"({mo.status})")
        print(f"  co-simulation wall / monolithic wall = {wall / wm:.2f}")
    return co.end_time / wall


def bench_three_hours():
    code = ("import resource, time, sys; sys.path.insert(0, %r)\n"
            "from orchestrator.app.runner import run_scenario\nfrom orchestrator.app.scenario import load_scenario\n"
            "import tempfile, pathlib\n"
            "sc = load_scenario('case1').with_overrides({'run': {'duration': 10800.0}})\n"
            "with tempfile.TemporaryDirectory() as d:\n"
            "    t0 = time.perf_counter(); r = run_scenario(sc, pathlib.Path(d) / 'r', progress=False, log=lambda *a: None)\n"
            "    w = time.perf_counter() - t0\n"
            "print(r.status, r.end_time, w, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)\n") % str(ROOT)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    status, end, wall, rss = out[-4], float(out[-3]), float(out[-2]), float(out[-1])
    print(f"\n[3 hours] Case 1, 10800 s of sea: {status}, wall {wall:.0f} s = {end / wall:.1f} simulated s per wall s, "
          f"peak resident memory {rss:.0f} MB")


def bench_compile():
    code = ("import time, sys; sys.path.insert(0, %r); t0 = time.perf_counter()\n"
            "from orchestrator.app.runner import run_scenario\nfrom orchestrator.app.scenario import load_scenario\n"
            "run_scenario(load_scenario('case1').with_overrides({'run': {'duration': 1.0}}), None, progress=False,"
            " log=lambda *a: None)\nprint(time.perf_counter() - t0)\n") % str(ROOT)
    ensure_fmus(BuildConfig(), ROOT / "build", log=lambda *_: None)
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "TLP_COSIM_CACHE_DIR": cache}
        run = lambda: float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,  # noqa: E731
                                           check=True).stdout.split()[-1])
        first, second = run(), run()
    print(f"\n[compile] a 1 s run with an empty kernel cache {first:.1f} s, with the cache {second:.1f} s: "
          f"compile time on first use {first - second:.1f} s")


def bench_moordyn(duration=600.0, H=0.05, dtM=0.001):
    from orchestrator.engine.slave import Slave
    d = ensure_fmus(BuildConfig(), ROOT / "build", log=lambda *_: None)
    T = 5.33e7
    s = Slave(d / "TlpTendonBeam.fmu", "tendon")
    s.initialize(0.0, {}, inputs={"hinge_fx": T, "hinge_fy": 0.0})
    fin = s.port(["hinge_fx", "hinge_fy"], write=True)
    out = s.port(["hinge_x", "hinge_y", "hinge_vx", "hinge_vy"])
    n = int(round(duration / H))
    t0 = time.perf_counter()
    for k in range(n):
        fin.write([T, 2e5 * np.sin(0.3 * k * H)])
        s.do_step(k * H, H)
        out.read()
    ours = duration / (time.perf_counter() - t0)
    s.close()
    try:
        import moordyn
    except ImportError:
        print("\n[MoorDyn] not installed (pip install moordyn): skipped")
        return
    As = np.pi / 4 * (0.6096**2 - 0.5890**2)
    EA, EI, m = 204e9 * As, 204e9 * np.pi / 64 * (0.6096**4 - 0.5890**4), 7800 * As
    stretch = T * 470.0 / EA
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "tendon.txt"
        f.write_text(f"""--------------------- MoorDyn Input File ------------------------------------
TLP tendon, tlp-cosim benchmark
----------------------- LINE TYPES ------------------------------------------
TypeName   Diam    Mass/m     EA     BA/-zeta    EI    Cd     Ca    CdAx    CaAx
(name)     (m)     (kg/m)     (N)    (N-s/-)     (N-m^2) (-)  (-)    (-)     (-)
tendon    0.6096  {m:.3f}  {EA:.6e}  -1.0  {EI:.6e}  1.0  1.0  0.0  0.0
---------------------- POINTS --------------------------------
ID     Attachment  X       Y     Z      M     V     CdA   CA
(#)    (-)         (m)     (m)   (m)    (kg)  (m^3) (m^2) (-)
1      Fixed       0       0    -500    0     0     0     0
2      Coupled     0       0    {-30.0 + stretch:.4f}    0     0     0     0
---------------------- LINES --------------------------------------
ID    LineType   AttachA  AttachB  UnstrLen  NumSegs  Outputs
(#)   (name)     (#)      (#)      (m)       (-)      (-)
1     tendon     1        2        470       50       -
---------------------- OPTIONS -----------------------------------------
{dtM}   dtM
9.81     g
1025     rho
500      WtrDpth
------------------------- OUTPUTS --------------------------------------
END
""")
        cwd = os.getcwd()
        os.chdir(tmp)
        # MoorDyn writes its progress to the C stdout at every step: send it to a file
        sys.stdout.flush()
        saved_fd = os.dup(1)
        log_fd = os.open(str(Path(tmp) / "moordyn.out"), os.O_WRONLY | os.O_CREAT)
        os.dup2(log_fd, 1)
        try:
            sysm = moordyn.Create(str(f))
            x = [0.0, 0.0, -30.0 + stretch]
            moordyn.Init(sysm, x, [0.0, 0.0, 0.0])
            t0 = time.perf_counter()
            for k in range(n):
                tt = k * H
                y = 2.0 * np.sin(0.3 * (tt + H))
                moordyn.Step(sysm, [y, 0.0, x[2]], [0.6 * np.cos(0.3 * (tt + H)), 0.0, 0.0], tt, H)
            theirs = duration / (time.perf_counter() - t0)
            moordyn.Close(sysm)
        finally:
            os.dup2(saved_fd, 1)
            os.close(saved_fd)
            os.close(log_fd)
            os.chdir(cwd)
    print(f"\n[MoorDyn] the tendon alone, 50 segments, {duration:g} s at a 0.05 s coupling step:")
    print(f"  our beam FMU (implicit Newmark, one step per 0.05 s, through FMI): {ours:.0f} simulated s per wall s")
    print(f"  MoorDyn {moordyn.__version__ if hasattr(moordyn, '__version__') else ''} (lumped mass, explicit, "
          f"dtM = {dtM} s): {theirs:.0f} simulated s per wall s")
    print(f"  ratio ours / MoorDyn = {ours / theirs:.1f}")


def bench_fmi_overhead(n=4000):
    """What one FMI call costs over the same Python call on the adapter: pythonfmu's C++ wrapper (the
    GIL, the conversion of the value lists) and the ctypes call, for the calls of a macro step."""
    from orchestrator.engine.slave import Slave
    import fmus.hull.tlp_hull_fmu as hull_adapter
    d = ensure_fmus(BuildConfig(), ROOT / "build", log=lambda *_: None)
    s = Slave(d / "TlpHull.fmu", "hull")
    s.initialize(0.0, {}, inputs={"hinge_x_end": 470.0})
    names = ["reaction_fx", "reaction_fy"] + [f"df{a}_d{b}" for a in "xy" for b in ("x", "y", "vx", "vy")]
    port = s.port(names)
    inp = s.port(["hinge_x_end", "hinge_y_end", "hinge_vx_end", "hinge_vy_end"], write=True)
    py = hull_adapter.TlpHull(instance_name="direct", resources=".")
    py.hinge_x_end = 470.0
    py.enter_initialization_mode()
    py.exit_initialization_mode()
    vrs = [i for i, v in py.vars.items() if v.name in names]
    vin = [i for i, v in py.vars.items() if v.name in ("hinge_x_end", "hinge_y_end", "hinge_vx_end", "hinge_vy_end")]

    def per_call(f):
        f()
        t0 = time.perf_counter()
        for _ in range(n):
            f()
        return (time.perf_counter() - t0) / n * 1e6

    st_fmi, st_py = s.get_state(), py._get_fmu_state()
    rows = [("getReal of the 10 interface outputs", per_call(port.read), per_call(lambda: py.get_real(vrs))),
            ("setReal of the 4 end-state inputs", per_call(lambda: inp.write([470.0, 0.0, 0.0, 0.0])),
             per_call(lambda: py.set_real(vin, [470.0, 0.0, 0.0, 0.0]))),
            ("setFMUstate", per_call(lambda: s.set_state(st_fmi)), per_call(lambda: py._set_fmu_state(st_py)))]
    print("\n[FMI overhead] the hull FMU, one call through FMI (RealPort) against the adapter's Python method:")
    for what, fmi, direct in rows:
        print(f"  {what:38s} {fmi:6.2f} us through FMI, {direct:6.2f} us in Python: {fmi - direct:5.2f} us of FMI")
    s.close()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=3600.0)
    ap.add_argument("--cases", default="case1", help="comma-separated: " + ", ".join(CASES))
    ap.add_argument("--skip-monolithic", action="store_true")
    ap.add_argument("--three-hours", action="store_true")
    ap.add_argument("--moordyn", action="store_true")
    ap.add_argument("--compile", action="store_true")
    ap.add_argument("--fmi-overhead", action="store_true")
    ap.add_argument("--moordyn-dt", type=float, default=0.001, help="MoorDyn's internal step dtM [s]")
    ap.add_argument("--moordyn-duration", type=float, default=600.0)
    a = ap.parse_args()
    print(f"python {platform.python_version()}, numpy {np.__version__}, {platform.machine()}, {os.cpu_count()} cores")
    if a.compile:
        bench_compile()
    if a.fmi_overhead:
        bench_fmi_overhead()
    with tempfile.TemporaryDirectory() as tmp:
        for name in a.cases.split(","):
            if name:
                bench_case(name, a.duration, not a.skip_monolithic, Path(tmp))
    if a.three_hours:
        bench_three_hours()
    if a.moordyn:
        bench_moordyn(a.moordyn_duration, dtM=a.moordyn_dt)
    print(f"\npeak resident memory of this process {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()
