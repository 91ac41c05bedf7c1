"""results.nc against CF-1.8, as the IOOS compliance-checker reads it: no error and no warning, with and
without tendon snapshots and wave elevations at points (it once had a fill value on its time
coordinate, 70 dotted attribute names and neither Conventions nor history)."""
import json

import pytest

import orchestrator as tlp


@pytest.mark.parametrize("extra", [{}, {"shape_interval": 0.5}])
def test_results_nc_is_cf_1_8_clean(extra, fmu_dir, tmp_path):
    from compliance_checker.runner import CheckSuite, ComplianceChecker
    res = tlp.run("case1", tmp_path / "r", fmu_dir=fmu_dir, figure=False, run={"duration": 2.0, **extra},
                  elevation_at=[-50.0, 0.0] if extra else None)
    nc = tmp_path / "r" / "results.nc"
    CheckSuite().load_all_available_checkers()
    report = tmp_path / "cf.json"
    ComplianceChecker.run_checker(str(nc), ["cf:1.8"], 0, "normal", output_filename=str(report), output_format="json")
    r = json.loads(report.read_text())["cf:1.8"]
    assert (r["high_count"], r["medium_count"]) == (0, 0), (r["high_priorities"], r["medium_priorities"])
    ds = res.dataset
    assert ds.attrs["Conventions"] == "CF-1.8" and ds.attrs["history"] and ds.attrs["scenario_hull_mass"] == 453.0
    assert ("tendon_height_m" in ds) == bool(extra)
