"""The FMUs outside our master: the SSP export against its schema, the same system run by fmpy's SSP runner
and by libcosim (Open Simulation Platform) against our master running the same explicit exchange, and
several FMUs (two of one kind) in one process."""
import re
import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pytest

from orchestrator.engine.cosimulation import CoSimulation
from orchestrator.app.runner import fmu_paths
from orchestrator.app.scenario import load_scenario
from orchestrator.export.ssp import export_ssp

pytestmark = pytest.mark.xdist_group("ssp")
H = 0.005
T = 5.0


@pytest.fixture(scope="module")
def scenario():
    return load_scenario("light-hull").with_overrides({"run": {"duration": T}})


@pytest.fixture(scope="module")
def ssp(fmu_dir, scenario, tmp_path_factory):
    return export_ssp(scenario, tmp_path_factory.mktemp("ssp") / "light.ssp", fmu_dir, step=H)


@pytest.fixture(scope="module")
def ours(fmu_dir, scenario, tmp_path_factory):
    """Our master running the explicit Jacobi exchange: hull surge after each step."""
    out = tmp_path_factory.mktemp("jacobi")
    sc = scenario.with_overrides({"run": {"coupling": "explicit-jacobi", "output_interval": H}})
    res = CoSimulation(sc, fmu_paths(fmu_dir, "beam"), out, progress=False).run()
    assert res.status == "completed", res.message
    return np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)["hull_surge_m"][1:]


# timeseries.csv holds 10 significant digits: |surge| <= 2 m rounds to within 1e-9 m
ROUNDING = 1e-9


def test_ssp_validates_against_the_ssp_schema(ssp):
    from fmpy.ssp.ssd import read_ssd, read_ssv
    ssd = read_ssd(str(ssp), validate=True)       # fmpy ships the SSP 1.0 XSDs and validates with them
    assert {c.name for c in ssd.system.elements} == {"waves", "hull", "tendon"}
    with tempfile.TemporaryDirectory() as tmp:
        zipfile.ZipFile(ssp).extract("resources/tlp.ssv", tmp)
        ps = read_ssv(str(Path(tmp) / "resources/tlp.ssv"), validate=True)
    names = {p.name for p in ps.parameters}
    assert {"hull.mass", "tendon.hinge_fx", "hull.hinge_y_end", "waves.Hs"} <= names


def test_fmpy_ssp_runner_matches_our_master_to_rounding(ssp, ours):
    from fmpy.ssp.ssd import read_ssv
    from fmpy.ssp.simulation import simulate_ssp
    with tempfile.TemporaryDirectory() as tmp:
        zipfile.ZipFile(ssp).extract("resources/tlp.ssv", tmp)
        ps = read_ssv(str(Path(tmp) / "resources/tlp.ssv"))
    r = simulate_ssp(str(ssp), stop_time=T, step_size=H, parameter_set=ps)
    # fmpy records the outputs after the step that starts at each row's time
    theirs = r["hull.hinge_y"]
    n = min(theirs.size, ours.size)
    assert n >= int(T / H) - 1
    np.testing.assert_allclose(theirs[:n], ours[:n], rtol=0, atol=ROUNDING)
    assert np.max(np.abs(ours)) > 1.0     # it moved: a 2 m free vibration, not a rest state


def _libcosim_hull_surge(ex, steps: int) -> list:
    """The hull's hinge_y after each of ``steps`` steps of a libcosim execution."""
    from libcosimpy.CosimObserver import CosimObserver
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    idx = ex.slave_index_from_instance_name("hull")
    vr = next(v.reference for v in ex.slave_variables(idx) if v.name.decode() == "hinge_y")
    out = []
    for _ in range(steps):
        assert ex.step(1)
        out.append(obs.last_real_values(idx, [vr])[0])
    return out


def test_libcosim_matches_our_master_to_rounding(ssp, ours):
    pytest.importorskip("libcosimpy")
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(H * 1e9)))
    theirs = _libcosim_hull_surge(ex, ours.size)
    np.testing.assert_allclose(theirs, ours, rtol=0, atol=ROUNDING)


def test_explicit_exchange_is_within_its_known_error_of_the_default_scheme(fmu_dir, scenario, ours, tmp_path):
    """The Jacobi exchange lags the hinge by one step: first order in H. At H = 0.005 s it is 0.43 %
    (RMS, relative) from the default motion/force Newton on this case (docs/other-tools.md); 1 % holds
    it with margin and fails if the exchange were wrong by a step or a sign."""
    res = CoSimulation(scenario, fmu_paths(fmu_dir, "beam"), tmp_path / "d", progress=False).run()
    assert res.status == "completed"
    d = np.genfromtxt(tmp_path / "d" / "timeseries.csv", delimiter=",", names=True)["hull_surge_m"][1:]
    n = min(d.size, ours.size)
    err = np.sqrt(np.mean((ours[:n] - d[:n]) ** 2)) / np.sqrt(np.mean(d[:n] ** 2))
    print(f"\nexplicit Jacobi vs default scheme, H = {H} s: {100 * err:.3f} %")
    assert 1e-4 < err < 0.01


def test_every_fmu_and_two_instances_of_one_in_a_single_process(fmu_dir):
    """Module names are unique per FMU, so all load side by side; two hull instances with different
    masses give different reactions, and the same mass the same."""
    from fmus.hull.fmu_modes import HINGE_MODE
    from orchestrator.engine.slave import Slave
    FIXED = HINGE_MODE.code_of("fixed")
    paths = {k: Path(fmu_dir) / f for k, f in (("waves", "TlpWaves.fmu"), ("hull", "TlpHull.fmu"),
                                                 ("beam", "TlpTendonBeam.fmu"), ("spring", "TlpTendonSpring.fmu"))}
    slaves = {k: Slave(p, k) for k, p in paths.items()}
    h2 = Slave(paths["hull"], "hull2")
    h3 = Slave(paths["hull"], "hull3")
    try:
        for k, s in slaves.items():
            s.initialize(0.0, {"hinge_mode": FIXED} if k == "hull" else {})
        h2.initialize(0.0, {"hinge_mode": FIXED, "mass": 4.53e6, "inertia_cm": 1.71e6})
        h3.initialize(0.0, {"hinge_mode": FIXED})
        for s in (*slaves.values(), h2, h3):
            s.do_step(0.0, 0.05)
        r1, r2, r3 = (s.get(["reaction_fx"])["reaction_fx"] for s in (slaves["hull"], h2, h3))
        assert r1 == r3
        # the heavy hull's weight less its buoyancy change: tens of MN less tension
        assert r1 - r2 > 1e7
    finally:
        for s in (*slaves.values(), h2, h3):
            s.close()


def test_the_osp_system_structure_loads_in_libcosim_and_runs_as_the_ssp(fmu_dir, scenario, ours, tmp_path):
    """OspSystemStructure.xml (tlp-cosim export-osp), libcosim's own configuration format: it loads with
    CosimExecution.from_osp_config_file and gives the SSP's hull surge, which is our master's, to the
    digits the CSV keeps."""
    pytest.importorskip("libcosimpy")
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from orchestrator.cli import main
    log_output_level(CosimLogLevel.ERROR)
    assert main(["export-osp", "light-hull", "--dt", str(H), "--duration", str(T), "--fmu-dir", str(fmu_dir),
                 "--out", str(tmp_path / "osp")]) == 0
    assert sorted(p.name for p in (tmp_path / "osp").iterdir()) == [".tlp-cosim-manifest.json", "OspSystemStructure.xml",
                                                                    "TlpHull.fmu", "TlpTendonBeam.fmu", "TlpWaves.fmu"]
    ex = CosimExecution.from_osp_config_file(str(tmp_path / "osp"))
    theirs = _libcosim_hull_surge(ex, ours.size)
    np.testing.assert_allclose(theirs, ours, rtol=0, atol=ROUNDING)


def test_export_picks_the_pairing_of_smaller_loop_gain_and_writes_it_into_the_ssp(fmu_dir, ssp, tmp_path, capsys):
    """The light hull keeps hull-motion (the tendon's top drives it); the paper's Case 1, heavy with its
    added mass, gets tendon-motion: the connections turn round, the FMUs' switches are in the parameter
    set (Booleans, which fmpy's runner can set), and the note gives both gains."""
    from fmpy.ssp.ssd import read_ssd, read_ssv
    notes = []
    heavy = export_ssp(load_scenario("case1").with_overrides({"run": {"duration": T}}), tmp_path / "c1.ssp",
                       fmu_dir, step=0.05, log=notes.append)
    m = re.fullmatch(r"pairing tendon-motion \(explicit loop gain (\S+); the other pairing's hull-motion (\S+); "
                     r"stable below 1\)", notes[0])
    assert m, notes[0]
    assert float(m[1]) < 0.01 < float(m[2])

    def hinge_links(path):
        ssd = read_ssd(str(path))
        return {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections
                if {c.startElement, c.endElement} == {"hull", "tendon"}}

    assert hinge_links(heavy) == {("tendon", "hinge_x", "hull", "hinge_x_end"),
                                  ("tendon", "hinge_vx", "hull", "hinge_vx_end"),
                                  ("hull", "hinge_y", "tendon", "hinge_y_end"),
                                  ("hull", "hinge_vy", "tendon", "hinge_vy_end"),
                                  ("hull", "reaction_fx", "tendon", "hinge_fx"),
                                  ("tendon", "reaction_fy", "hull", "hinge_fy")}
    assert ("tendon", "hinge_y", "hull", "hinge_y_end") in hinge_links(ssp)       # the light hull's pairing
    with tempfile.TemporaryDirectory() as tmp:
        zipfile.ZipFile(heavy).extract("resources/tlp.ssv", tmp)
        ps = {p.name: p.value for p in read_ssv(str(Path(tmp) / "resources/tlp.ssv")).parameters}
    assert all(ps[k] in (True, "true") for k in ("hull.lateral_force_input", "tendon.top_motion_input",
                                                  "hull.extrapolate_inputs", "tendon.extrapolate_inputs",
                                                  "waves.extrapolate_inputs"))
    # the command line says what it chose, and a forced pairing says that it was forced
    from orchestrator.cli import main
    assert main(["export-ssp", "case1", "--dt", "0.05", "--duration", str(T), "--pairing", "hull-motion",
                 "--fmu-dir", str(fmu_dir), "--out", str(tmp_path / "forced.ssp")]) == 0
    out = capsys.readouterr().out
    assert "pairing hull-motion, not the smaller: as asked (explicit loop gain" in out
    assert ("tendon", "hinge_y", "hull", "hinge_y_end") in hinge_links(tmp_path / "forced.ssp")
    # a step longer than the scenario's row interval (0.1 s) is the importer's business, not an error
    assert main(["export-ssp", "case1", "--dt", "0.2", "--duration", str(T), "--fmu-dir", str(fmu_dir),
                 "--out", str(tmp_path / "coarse.ssp")]) == 0
    assert "pairing tendon-motion" in capsys.readouterr().out


@pytest.mark.parametrize("fmt", ["ssp", "osp"])
def test_an_export_refuses_fmus_of_another_mesh_than_the_scenarios(fmt, fmu_dir, tmp_path):
    """FMUs of 50 nodes are never exported under a scenario of 10 (the export would carry the FMUs' mesh
    under the scenario's name); nothing is written."""
    from orchestrator.app import exports
    from orchestrator.app.runner import FmuMismatchError
    sc = load_scenario("case1").with_overrides({"build": {"tendon_nodes": 10}})
    out = tmp_path / ("c1.ssp" if fmt == "ssp" else "c1-osp")
    with pytest.raises(FmuMismatchError, match=r"50 nodes but the scenario has build.tendon_nodes = 10"):
        (exports.export_ssp if fmt == "ssp" else exports.export_osp)(sc, out, fmu_dir, step=0.05)
    assert not out.exists()


@pytest.mark.slow
def test_a_jonswap_case1_runs_in_fmpy_and_libcosim_as_in_our_master(fmu_dir, tmp_path):
    """The sea's choices (spectrum, stretching, frequency rule) are Integer codes, which every importer
    sets: Case 1 in a JONSWAP sea (Tp 15 s, the DNV gamma, vertical stretching, the paper's upper band
    frequencies, Hs 6 m) exports to SSP and runs 200 s in fmpy's SSP runner and in libcosim as our master's
    explicit exchange runs it, to the rounding of our CSV; the elevation they record is that sea's."""
    from fmpy.ssp.ssd import read_ssv
    from fmpy.ssp.simulation import simulate_ssp
    from fmus.waves.sea_parameters import make_wave_field
    h, t_end = 0.05, 200.0
    sc = load_scenario("case1").with_overrides({
        "waves": {"spectrum": "jonswap", "Hs": 6.0, "Tp": 15.0, "gamma": 0.0, "stretching": "vertical",
                  "frequency_rule": "upper"},
        "run": {"duration": t_end, "macro_step": h}})
    ssp = export_ssp(sc, tmp_path / "jonswap.ssp", fmu_dir, step=h)
    with zipfile.ZipFile(ssp) as z:
        ssv = z.read("resources/tlp.ssv").decode()
    # the codes are in the parameter set fmpy's runner applies (pierson-moskowitz, wheeler, median are 0)
    for name, code in (("spectrum", 1), ("stretching", 2), ("frequency_rule", 1)):
        assert re.search(rf'name="waves\.{name}">\s*<ssv:Integer value="{code}"', ssv), name
    sc_j = sc.with_overrides({"run": {"coupling": "explicit-jacobi", "output_interval": h}})
    res = CoSimulation(sc_j, fmu_paths(fmu_dir, "beam"), tmp_path / "ours", progress=False).run()
    assert res.status == "completed", res.message
    rows = np.genfromtxt(tmp_path / "ours" / "timeseries.csv", delimiter=",", names=True)
    ours = rows["hull_surge_m"][1:]
    steps = int(round(t_end / h))
    with tempfile.TemporaryDirectory() as tmp:
        zipfile.ZipFile(ssp).extract("resources/tlp.ssv", tmp)
        ps = read_ssv(str(Path(tmp) / "resources/tlp.ssv"))
    r = simulate_ssp(str(ssp), stop_time=t_end, step_size=h, parameter_set=ps)
    scale = np.max(np.abs(ours))
    assert scale > 0.5                                  # the sea moved the hull
    _same_run(r["hull.hinge_y"][:steps], ours[:steps], h, "fmpy")
    # the elevation at y = 0 is the JONSWAP sea of the scenario, not the default Pierson-Moskowitz one
    field = make_wave_field(sc.sea())
    times = r["time"][:steps] + h
    np.testing.assert_allclose(r["waves.eta"][:steps], field.elevation(0.0, times), rtol=0, atol=1e-9)
    pm = make_wave_field({**sc.sea(), "spectrum": "pierson-moskowitz", "Tp": 0.0, "gamma": 3.3})
    assert np.max(np.abs(pm.elevation(0.0, times) - r["waves.eta"][:steps])) > 1.0
    if pytest.importorskip("libcosimpy"):
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
        log_output_level(CosimLogLevel.ERROR)
        ex = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(h * 1e9)))
        _same_run(np.array(_libcosim_hull_surge(ex, steps)), ours[:steps], h, "libcosim")


def _same_run(theirs, ours, h, tool, early=60.0):
    """The same exchange of the same FMUs, run to the end: equal to our CSV's rounding over the first
    ``early`` s. Past it a difference at the last bits (the order of some floating-point operation, which
    the rounding of the CSV hides) grows: in this sea the hull's surge doubles a perturbation every few seconds, so 1e-12 m becomes
    1e-8 m by 100 s and metres by 200 s (its standard deviation over 60-200 s was 4 % apart). So only
    the first ``early`` s are compared point by point; the record's length and finiteness are checked."""
    k = int(round(early / h))
    scale = max(np.max(np.abs(ours)), 1.0)
    assert theirs.size == ours.size and np.all(np.isfinite(theirs)), f"{tool} stopped early"
    np.testing.assert_allclose(theirs[:k], ours[:k], rtol=0, atol=1e-9 * scale)
    first = np.flatnonzero(np.abs(theirs - ours) > 1e-9 * scale)
    print(f"\n{tool}: surge equal to rounding up to {h * (first[0] if first.size else theirs.size):g} s")
