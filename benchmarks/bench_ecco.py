"""libcosim's ECCO algorithm on the hinge, against its fixed-step algorithm: the candidate of docs/coupling.md
("The pairing for a heavy hull") that was measured and not kept.

    python benchmarks/bench_ecco.py [--case case1] [--duration 60] [--tolerances 1e-2,1e-4]

ECCO (Sadjina and Pedersen 2020) adapts the step to the power residual of declared power bonds. Here the
bond is the hinge's lateral force and velocity, in the OSP system structure ``tlp-cosim export-osp``
writes (its two connections get ``powerBond`` and causalities, the algorithm becomes ``ecco`` with an
``EccoConfiguration``: initial step 0.05 s, between 0.005 and 0.2 s). For each pairing and tolerance: how
far it runs, the steps it took, the wall time, and the relative RMS error of the hull surge against our
master's default run; and the same for libcosim's fixed step of 0.05 s.
"""
from __future__ import annotations

import argparse
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

# the hinge's lateral (force, velocity) connections of each pairing, as (source, destination)
BONDS = {"tendon-motion": [("hull", "hinge_vy", "tendon", "hinge_vy_end"),
                           ("tendon", "reaction_fy", "hull", "hinge_fy")],
         "hull-motion": [("tendon", "hinge_vy", "hull", "hinge_vy_end"),
                         ("hull", "reaction_fy", "tendon", "hinge_fy")]}
ECCO = ("<EccoConfiguration><SafetyFactor>0.8</SafetyFactor><StepSize>0.05</StepSize>"
        "<MinimumStepSize>0.005</MinimumStepSize><MaximumStepSize>0.2</MaximumStepSize>"
        "<MinimumChangeRate>0.2</MinimumChangeRate><MaximumChangeRate>1.5</MaximumChangeRate>"
        "<ProportionalGain>0.2</ProportionalGain><IntegralGain>0.15</IntegralGain>"
        "<RelativeTolerance>{tol}</RelativeTolerance><AbsoluteTolerance>{tol}</AbsoluteTolerance>"
        "</EccoConfiguration>")


def with_ecco(xml: str, pairing: str, tol: float) -> str:
    """The structure with the hinge's power bond and the ECCO algorithm."""
    for sf, sv, df, dv in BONDS[pairing]:
        pat = (rf'<VariableConnection>\s*<Variable simulator="{sf}" name="{re.escape(sv)}" />\s*'
               rf'<Variable simulator="{df}" name="{re.escape(dv)}" />\s*</VariableConnection>')
        m = re.search(pat, xml)
        if m is None:
            raise RuntimeError(f"no connection {sf}.{sv} -> {df}.{dv} in the structure")
        xml = xml.replace(m.group(0), f'<VariableConnection powerBond="hinge">'
                                      f'<Variable simulator="{sf}" name="{sv}" causality="output"/>'
                                      f'<Variable simulator="{df}" name="{dv}" causality="input"/>'
                                      f'</VariableConnection>')
    xml = xml.replace("<Algorithm>fixedStep</Algorithm>", "<Algorithm>ecco</Algorithm>")
    return xml.replace("</OspSystemStructure>", ECCO.format(tol=tol) + "</OspSystemStructure>")


def run(folder: Path, T: float):
    """(times [s], hull surge [m], completed) of libcosim's run of the structure in ``folder``."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_osp_config_file(str(folder))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    idx = ex.slave_index_from_instance_name("hull")
    vr = next(v.reference for v in ex.slave_variables(idx) if v.name.decode() == "hinge_y")
    ts, ys = [0.0], [0.0]
    while ts[-1] < T - 1e-9:
        if not ex.step(1):
            return np.array(ts), np.array(ys), False
        ts.append(ex.status().current_time / 1e9)
        ys.append(obs.last_real_values(idx, [vr])[0])
    return np.array(ts), np.array(ys), True


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="case1")
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--tolerances", default="1e-2,1e-4")
    ap.add_argument("--fmu-dir", help="built FMUs (default: build them into a temporary folder)")
    args = ap.parse_args(argv)
    from orchestrator.app.runner import run_scenario
    from orchestrator.app.scenario import load_scenario
    from orchestrator.export.ssp import export_osp
    T = args.duration
    sc = load_scenario(args.case).with_overrides({"run": {"duration": T, "output_interval": 0.05}})
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        fmu_dir = args.fmu_dir
        if fmu_dir is None:
            from orchestrator.app.build import BuildConfig, build_all
            build_all(tmp / "fmus", BuildConfig(), log=lambda *a: None)
            fmu_dir = tmp / "fmus"
        run_scenario(sc, tmp / "ref", fmu_dir=fmu_dir, progress=False, log=lambda *a: None)
        d = np.genfromtxt(tmp / "ref" / "timeseries.csv", delimiter=",", names=True)
        print(f"{args.case}, {T:g} s; error: relative RMS of the hull surge against our master's default run")
        print("| pairing | algorithm | runs | steps | smallest / median step | wall | error |")
        print("|---|---|---|---:|---|---:|---:|")
        for pairing in BONDS:
            for tol in [None] + [float(x) for x in args.tolerances.split(",")]:
                folder = tmp / f"{pairing}_{tol}"
                path = export_osp(sc, folder, fmu_dir, step=0.05, pairing=pairing)
                if tol is not None:
                    path.write_text(with_ecco(path.read_text(), pairing, tol))
                t0 = time.perf_counter()
                t, y, done = run(folder, T)
                wall = time.perf_counter() - t0
                dt = np.diff(t)
                m = d["time_s"] <= t[-1] + 1e-9
                ref = d["hull_surge_m"][m]
                err = np.sqrt(np.mean((np.interp(d["time_s"][m], t, y) - ref) ** 2)) / np.sqrt(np.mean(ref ** 2))
                algo = "fixedStep 0.05 s" if tol is None else f"ecco, tolerance {tol:g}"
                print(f"| {pairing} | {algo} | {'%g s' % T if done else 'stops at %.3g s' % t[-1]} | {dt.size} | "
                      f"{dt.min():.3g} / {np.median(dt):.3g} s | {wall:.1f} s | "
                      f"{'%.3f %%' % (100 * err) if done else '-'} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
