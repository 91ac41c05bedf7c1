"""The FMUs in an environment that has only what they declare they need (docs/other-tools.md): fmpy,
libcosimpy, numpy, scipy and numba, and not this project. Each FMU runs alone in fmpy with the example
inputs of examples/fmu-inputs/, and an exported SSP runs in fmpy's SSP runner and in libcosim; every
number equals the one the same FMUs give in the project's own environment (the same physics, packed in
the FMU, run by the same library versions)."""
import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.slow

ROOT = Path(__file__).parents[1]
INPUTS = ROOT / "examples" / "fmu-inputs"

# (FMU, input file, stop time [s], output interval [s], outputs, start values): docs/other-tools.md's commands
JOBS = [("beam", "tendon_pull.csv", 60.0, 0.05, ["hinge_y", "probe_y"], {}),
        ("spring", "tendon_pull.csv", 60.0, 0.5, ["hinge_x", "hinge_y"], {}),
        ("hull", "hull_motion.csv", 20.0, 0.05, ["reaction_fx", "reaction_fy", "pitch"], {"mass": 453.0, "inertia_cm": 171.0}),
        ("waves", "waves_stations.csv", 20.0, 0.1, ["eta", "station[1].u", "station[3].u"], {"Hs": 9.0, "seed": 3})]

DRIVER = r'''
import importlib.util, json, os, sys, tempfile, zipfile
job = json.loads(open(sys.argv[1]).read())
out = {"project_importable": [m for m in ("fmus", "orchestrator") if importlib.util.find_spec(m) is not None]}
from fmpy import simulate_fmu
from fmpy.util import read_csv
for name, path, csv, stop, dt, outputs, start in job["fmus"]:
    r = simulate_fmu(path, input=read_csv(csv), stop_time=stop, output_interval=dt, output=outputs,
                     start_values=start)
    out[name] = {v: r[v].tolist() for v in outputs}
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssv
with tempfile.TemporaryDirectory() as tmp:
    zipfile.ZipFile(job["ssp"]).extract("resources/tlp.ssv", tmp)
    ps = read_ssv(os.path.join(tmp, "resources", "tlp.ssv"))
r = simulate_ssp(job["ssp"], stop_time=job["T"], step_size=job["H"], parameter_set=ps)
out["ssp_fmpy"] = r["hull.hinge_y"].tolist()
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
ex = CosimExecution.from_ssp_file(job["ssp"], step_size=int(round(job["H"] * 1e9)))
obs = CosimObserver.create_last_value()
ex.add_observer(obs)
idx = ex.slave_index_from_instance_name("hull")
vr = next(v.reference for v in ex.slave_variables(idx) if v.name.decode() == "hinge_y")
vals = []
for _ in range(int(round(job["T"] / job["H"]))):
    assert ex.step(1)
    vals.append(obs.last_real_values(idx, [vr])[0])
out["ssp_libcosim"] = vals
open(job["out"], "w").write(json.dumps(out))
sys.stdout.flush()
os._exit(0)     # past the teardown of scipy's libgfortran with numba-cached kernels (docs/fmi-notes.md)
'''


def _run_driver(python, job_file, cwd, env):
    r = subprocess.run([python, "-c", DRIVER, str(job_file)], capture_output=True, text=True, cwd=cwd, env=env,
                       timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]


def test_the_fmus_run_where_only_their_declared_dependencies_are_installed(built_fmus, tmp_path):
    import fmpy

    import numba
    import scipy
    from importlib.metadata import version

    from orchestrator.app.scenario import load_scenario
    from orchestrator.export.ssp import export_ssp
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    pins = [f"fmpy=={fmpy.__version__}", f"libcosimpy=={version('libcosimpy')}", f"numpy=={np.__version__}",
            f"scipy=={scipy.__version__}", f"numba=={numba.__version__}"]
    pip = subprocess.run([str(venv / "bin" / "pip"), "install", "-q", *pins], capture_output=True, text=True,
                         timeout=900)
    assert pip.returncode == 0, pip.stderr[-3000:]
    fmu_dir = built_fmus["waves"].parent
    H, T = 0.005, 2.0
    ssp = export_ssp(load_scenario("light-hull").with_overrides({"run": {"duration": T}}), tmp_path / "light.ssp",
                     fmu_dir, step=H)
    assert zipfile.is_zipfile(ssp)
    job = {"fmus": [(n, str(built_fmus[n]), str(INPUTS / csv), stop, dt, outs, start)
                    for n, csv, stop, dt, outs, start in JOBS], "ssp": str(ssp), "H": H, "T": T}
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    results = {}
    for label, python in (("alone", str(venv / "bin" / "python")), ("project", sys.executable)):
        job_file = tmp_path / f"{label}.json"
        job_file.write_text(json.dumps({**job, "out": str(tmp_path / f"{label}-out.json")}))
        _run_driver(python, job_file, tmp_path, env)
        results[label] = json.loads((tmp_path / f"{label}-out.json").read_text())
    alone, ours = results["alone"], results["project"]
    assert alone["project_importable"] == [], "the stand-alone environment must not have this project"
    for name, *_ in JOBS:
        for var, values in ours[name].items():
            np.testing.assert_array_equal(alone[name][var], values, err_msg=f"{name}.{var}")
    np.testing.assert_array_equal(alone["ssp_fmpy"], ours["ssp_fmpy"])
    np.testing.assert_array_equal(alone["ssp_libcosim"], ours["ssp_libcosim"])
    # and they did something: the pulled tendon moved, the sea rose and fell, the hull's light-hull swing
    assert max(alone["beam"]["hinge_y"]) > 0.1 and np.ptp(alone["waves"]["eta"]) > 1.0
    assert max(np.abs(alone["ssp_libcosim"])) > 1.0
