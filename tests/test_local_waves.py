"""The bodies' own sea (run.wave_evaluation = local) is the waves FMU's sea, bit for bit.

With local waves, the hull and tendon FMUs evaluate the same WaveField, from the same parameters,
at the stations they would have given the waves FMU, with the same compiled kernel; the kernel's
result for a run of stations does not depend on the stations before it in the call. So the two
runs must agree exactly. One caveat, and the reason for the step here: the waves FMU computes the
sea at t_n + H (its communication point after doStep(t_n, H)) where a body steps from n H; with
H = 0.0625 s (a power of two) both times are exact, so nothing but the evaluation differs.
"""
import numpy as np
import pytest

from orchestrator.engine.cosimulation import CoSimulation
from orchestrator.app.runner import fmu_paths
from orchestrator.app.scenario import load_scenario


@pytest.mark.parametrize("case,forcing,displaced", [("case1", "all", False), ("case2", "hull", False),
                                                    ("case1", "all", True)])
def test_local_waves_equal_the_waves_fmu(fmu_dir, tmp_path, case, forcing, displaced):
    sc = load_scenario(case).with_overrides({"run": {"duration": 20.0, "macro_step": 0.0625, "output_interval": 0.0625,
                                                     "forcing": forcing, "displaced_kinematics": displaced},
                                             "waves": {"Hs": 4.5 if case == "case2" else 9.0, "ramp_time": 5.0}})
    out = {}
    for mode in ("fmu", "local"):
        s = sc.with_overrides({"run": {"wave_evaluation": mode}})
        res = CoSimulation(s, fmu_paths(fmu_dir, "beam"), tmp_path / mode, progress=False).run()
        assert res.status == "completed", res.message
        assert res.diagnostics["wave_evaluation"] == mode
        out[mode] = (tmp_path / mode / "timeseries.csv").read_bytes()
    assert out["local"] == out["fmu"]
    # and the sea did load the bodies: the surge moved
    d = np.genfromtxt(tmp_path / "local" / "timeseries.csv", delimiter=",", names=True)
    assert np.ptp(d["hull_surge_m"]) > 0.1
    assert np.ptp(d["eta_m"]) > 1.0
