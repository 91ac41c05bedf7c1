"""The Python API (orchestrator/app/api.py): runs return their data as pandas and xarray with units,
the result files describe themselves, the tendon's node fields agree with the hull's motion, and no
run overwrites another's folder unless asked."""
import math

import numpy as np
import pytest

import orchestrator as tlp
from orchestrator.app import toml_io
from orchestrator.app.runner import OutDirError
from orchestrator.cli import main

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def sea(fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("api") / "sea"
    # 20 s past the sea's 20 s ramp, where the fatigue count begins
    return tlp.run("case1", out, fmu_dir=fmu_dir, run={"duration": 40.0, "shape_interval": 1.0})


def test_a_run_gives_its_series_as_a_dataframe_and_a_dataset_with_units(sea):
    import xarray as xr
    assert sea.status == "completed" and sea.end_time_s == pytest.approx(40.0)
    ts = sea.timeseries
    assert ts.index.name == "time_s" and ts.index[-1] == pytest.approx(40.0)
    assert {"hull_surge_m", "top_tension_N", "eta_m", "tendon_surge_282m_m"} <= set(ts.columns)
    ds = xr.open_dataset(sea.folder / "results.nc")
    assert ds.hull_surge_m.units == "m" and ds.top_tension_N.units == "N" and ds.hull_pitch_rad.units == "rad"
    assert "surge of the hinge" in ds.hull_surge_m.long_name
    np.testing.assert_array_equal(ds.hull_surge_m.values, ts.hull_surge_m.values)
    # the scenario travels in the file: it reads back to the same resolved scenario
    again = tlp.scenario(toml_io.loads(ds.attrs["scenario_toml"]))
    assert again.identity() == sea.scenario.identity() == ds.attrs["scenario_sha256"]
    assert ds.attrs["scenario_hull_mass"] == 453.0
    assert (sea.folder / "summary.png").stat().st_size > 10000


def test_the_tendon_nodes_over_time_end_at_the_hinge_and_the_mwl_height_converts(sea):
    """The top node is the hinge: its lateral position is the hull surge and its height the tendon
    length plus the heave, at every snapshot; z from the mean water level is that height less the
    depth (OpenFAST and OrcaFlex's convention)."""
    ds = sea.dataset
    sc = sea.scenario
    n = sc["build"]["tendon_nodes"]
    assert ds.tendon_lateral_m.dims == ("shape_time_s", "node") and ds.sizes["node"] == n
    assert ds.sizes["shape_time_s"] >= 20
    at = ds.sel(time_s=ds.shape_time_s.values)
    np.testing.assert_allclose(ds.tendon_lateral_m.isel(node=-1).values, at.hull_surge_m.values, atol=1e-9)
    np.testing.assert_allclose(ds.tendon_height_m.isel(node=-1).values,
                               at.hull_heave_m.values + sc["tendon"]["length"], atol=1e-6)
    np.testing.assert_allclose(ds.hinge_z_mwl_m.values, ds.hull_heave_m.values + sc["tendon"]["length"]
                               - sc["hull"]["water_depth"], atol=1e-12)
    assert ds.hinge_z_mwl_m.values[0] == pytest.approx(470.0 - 500.0, abs=1e-3)


def test_no_run_overwrites_another_unless_asked(fmu_dir, tmp_path):
    folder = tmp_path / "run"
    first = tlp.run("case1", folder, fmu_dir=fmu_dir, figure=False, run={"duration": 3.0})
    # the same scenario again into its folder: allowed (the same results)
    again = tlp.run(first.scenario, folder, fmu_dir=fmu_dir, figure=False)
    assert again.status == "completed"
    with pytest.raises(OutDirError, match="another run"):
        tlp.run(first.scenario, folder, fmu_dir=fmu_dir, run={"duration": 2.0})
    assert main(["run", "case1", "--duration", "2", "--out", str(folder), "--fmu-dir", str(fmu_dir)]) == 2
    assert tlp.open_results(folder).end_time_s == pytest.approx(3.0)      # untouched
    r = tlp.run(first.scenario, folder, fmu_dir=fmu_dir, overwrite=True, figure=False, run={"duration": 2.0})
    assert r.end_time_s == pytest.approx(2.0) and tlp.open_results(folder).end_time_s == pytest.approx(2.0)
    # a user's own file is not the tool's: left alone by a rerun, and never replaced
    (folder / "notes.txt").write_text("mine")
    (folder / "summary.png").write_text("my figure")          # figure=False wrote none: not in the manifest
    with pytest.raises(OutDirError, match="summary.png would be replaced but this tool did not write it"):
        tlp.run(r.scenario, folder, fmu_dir=fmu_dir, overwrite=True)
    tlp.run(r.scenario, folder, fmu_dir=fmu_dir, overwrite=True, figure=False, run={"duration": 1.0})
    assert (folder / "notes.txt").read_text() == "mine" and (folder / "summary.png").read_text() == "my figure"
    with pytest.raises(TypeError, match="overwrite='false': must be True or False"):
        tlp.run(r.scenario, folder, fmu_dir=fmu_dir, overwrite="false")


def test_run_many_and_open_results_and_the_plot_command(fmu_dir, tmp_path):
    runs = tlp.run_many(["light-hull", tlp.scenario("light-hull", hull={"CD": 0.5})], tmp_path / "batch",
                        fmu_dir=fmu_dir, run={"duration": 2.0})
    assert [r.status for r in runs] == ["completed", "completed"]
    one = tlp.run_many("light-hull", tmp_path / "one", fmu_dir=fmu_dir, figure=False, run={"duration": 1.0})
    assert len(one) == 1 and one[0].scenario.name == "light-hull"      # a name, not its characters
    assert runs[1].scenario["hull"]["CD"] == 0.5 and runs[0].scenario["hull"]["CD"] != 0.5
    assert main(["plot", str(runs[0].folder), "--out", str(tmp_path / "f.png")]) == 0
    assert (tmp_path / "f.png").stat().st_size > 10000
    with pytest.raises(FileNotFoundError, match="not a result folder"):
        tlp.open_results(tmp_path)
    with pytest.raises(ValueError, match="unknown section"):
        tlp.scenario("case1", sea={"Hs": 1.0})
    assert math.isfinite(runs[0].timeseries.hull_surge_m.iloc[-1])


def test_the_dataset_carries_the_loads_along_the_tendon_and_their_fatigue(sea):
    from fmus.tendon.properties import TendonProperties
    ds = sea.dataset
    sc = sea.scenario
    q = TendonProperties().net_buoyancy            # the presets keep the tendon's default section
    L, n = sc["tendon"]["length"], sc["build"]["tendon_nodes"]
    at = ds.sel(time_s=ds.shape_time_s.values)
    np.testing.assert_allclose(ds.tendon_effective_tension_N.isel(node=-1).values, at.top_tension_N.values, rtol=1e-12)
    np.testing.assert_allclose(ds.tendon_effective_tension_N.isel(node=0).values,
                               at.top_tension_N.values + q * (L - L / n), rtol=1e-12)
    np.testing.assert_allclose(ds.anchor_tension_N.values, ds.top_tension_N.values + q * L, rtol=1e-12)
    assert ds.attrs["min_top_tension_N"] == pytest.approx(float(ds.top_tension_N.min()))
    assert np.all(ds.tendon_bending_moment_Nm.isel(node=-1).values == 0.0)        # the pinned top
    assert np.all(ds.tendon_bending_moment_max_Nm.values >= ds.tendon_bending_moment_Nm.max("shape_time_s").values)
    assert ds.attrs["fatigue_axial_damage_per_year"] > 0 and np.all(ds.tendon_fatigue_damage_per_year.values > 0)
    # one fatigue count: run.json's and results.nc's are the same numbers, over the same window (past
    # the ramp), and the per-node count at the pinned top (no bending) is the axial one of its snapshots
    from orchestrator.analysis.fatigue import miner_damage
    fat = sea.run_json["fatigue"]
    assert fat["from_s"] == ds.attrs["fatigue_from_s"] == pytest.approx(sc["waves"]["ramp_time"])
    assert fat["damage_per_year"] == ds.attrs["fatigue_axial_damage_per_year"]
    assert fat["life_years"] == ds.attrs["fatigue_axial_life_years"]
    past = at.time_s.values >= fat["from_s"]
    top = miner_damage(at.top_tension_N.values[past] / TendonProperties().steel_area,
                       float(at.time_s.values[past][-1] - at.time_s.values[past][0]))
    assert float(ds.tendon_fatigue_damage_per_year.isel(node=-1)) == pytest.approx(top["damage_per_year"], rel=1e-9)


def test_a_regular_wave_reaches_the_run_through_the_fmus(fmu_dir, tmp_path):
    """An Airy wave of 6 m and 12 s (spectrum = regular): after the 20 s ramp the elevation at y = 0
    swings between +3 and -3 m with crests 12 s apart, through the FMUs as written to timeseries.csv."""
    r = tlp.run("case1", tmp_path / "reg", fmu_dir=fmu_dir, figure=False,
                waves={"spectrum": "regular", "Hs": 6.0, "Tp": 12.0}, run={"duration": 50.0})
    ts = r.timeseries[r.timeseries.index >= 20.0]
    assert ts.eta_m.max() == pytest.approx(3.0, abs=1e-6) and ts.eta_m.min() == pytest.approx(-3.0, abs=1e-6)
    crests = ts.eta_m.index[(ts.eta_m.shift(1) < ts.eta_m) & (ts.eta_m.shift(-1) < ts.eta_m)]
    assert np.diff(crests.to_numpy()) == pytest.approx(12.0, abs=0.11)


def test_the_elevation_at_named_points_is_the_runs_own_sea(sea, fmu_dir, tmp_path):
    """At y = 0 it is the eta_m column the FMUs wrote, to the 10 digits the CSV keeps (the same wave
    code, the same phases); elsewhere it travels: a regular wave half a wavelength on is its opposite."""
    e = sea.elevation_at([0.0, -100.0])
    np.testing.assert_allclose(e["eta_y0m_m"].to_numpy(), sea.timeseries.eta_m.to_numpy(), rtol=1e-9, atol=1e-12)
    k = 2 * np.pi / 12.0
    from fmus.waves.dispersion import wave_number
    half = np.pi / wave_number(np.array([k]), 500.0, 9.81)[0]
    r = tlp.run("case1", tmp_path / "reg", fmu_dir=fmu_dir, figure=False, elevation_at=[0.0, half],
                waves={"spectrum": "regular", "Hs": 6.0, "Tp": 12.0}, run={"duration": 5.0})
    ds = r.dataset
    np.testing.assert_allclose(ds.eta_at_points_m.isel(point=1).values, -ds.eta_at_points_m.isel(point=0).values,
                               atol=1e-9)
    assert list(ds.point_y_m.values) == [0.0, pytest.approx(half)]
    assert main(["run", "case1", "--duration", "1", "--elevation-at", "0,x", "--out", str(tmp_path / "bad")]) == 2
    # a point that is not finite is refused before the run: nothing is written
    with pytest.raises(ValueError, match="give finite positions"):
        tlp.run("case1", tmp_path / "nan", fmu_dir=fmu_dir, elevation_at=[float("nan")])
    assert not (tmp_path / "nan").exists()


def test_the_plot_command_draws_the_tendon_loads_where_there_are_snapshots(sea):
    assert main(["plot", str(sea.folder)]) == 0
    assert (sea.folder / "summary.png").stat().st_size > 10000
    assert (sea.folder / "tendon_loads.png").stat().st_size > 10000


def test_the_applied_sea_is_recorded_with_its_resolved_values(fmu_dir, tmp_path):
    """JONSWAP with gamma = 0 (DNV's value) and Tp = 0 (the PM peak of its Hs): run.json and results.nc
    carry the values applied, not the zeros given."""
    from fmus.waves.spectra import PiersonMoskowitz, dnv_gamma
    r = tlp.run("case1", tmp_path / "j", fmu_dir=fmu_dir, figure=False, run={"duration": 1.0},
                waves={"spectrum": "jonswap", "gamma": 0.0, "Tp": 0.0, "Hs": 6.0})
    sea = r.run_json["applied_sea"]
    tp = 2 * math.pi / PiersonMoskowitz(6.0).peak_frequency
    assert sea["Tp_s"] == pytest.approx(tp) and sea["gamma"] == pytest.approx(dnv_gamma(6.0, tp))
    assert sea["peak_frequency_Hz"] == pytest.approx(1 / tp) and sea["Hs_m"] == 6.0 and sea["seed"] == 1
    ds = r.dataset
    assert ds.attrs["applied_sea_gamma"] == pytest.approx(sea["gamma"]) and ds.attrs["applied_sea_Tp_s"] == sea["Tp_s"]
    # free vibration applies no sea, whatever waves.Hs says: the record says calm, and why
    calm = tlp.run("case1", tmp_path / "free", fmu_dir=fmu_dir, figure=False, run={"duration": 1.0, "forcing": "none"})
    sea = calm.run_json["applied_sea"]
    assert sea["Hs_m"] == 0.0 and sea["forcing"] == "none" and sea["Tp_s"] is None
    assert calm.run_json["scenario"]["waves"]["Hs"] == 9.0
    # the paper's section: the stress warning before the run, in run.json and in the results; the
    # fatigue life of the run's tension with its S-N curve
    assert any("a real steel section would yield" in w for w in calm.run_json["physical_limits"])
    assert any("a real steel section would yield" in w for w in calm.warnings)
    assert calm.run_json["fatigue"]["sn_curve"].startswith("DNV-RP-C203 D")


def test_the_lazy_api_is_listed_for_completion():
    """dir(orchestrator) hid the API (lazy loading without __dir__): a notebook did not offer run."""
    import orchestrator
    assert {"run", "run_many", "scenario", "open_results", "Results"} <= set(dir(orchestrator))
