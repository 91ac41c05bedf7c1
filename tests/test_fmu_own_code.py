"""An FMU runs the physics packed inside it, and the master refuses FMUs of other sizes or sources.

The FMUs carry the physics as a package named after the sources' hash (tlp_fmus_<hash>), imported
from their own resources. Sabotaging the checkout's imported ``fmus`` package, which the
orchestrator itself has loaded, must leave an FMU run unchanged, bit for bit.
"""
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import fmus.hull.pitch_dynamics
import fmus.hull.properties
import fmus.tendon.beam
import fmus.waves.wave_field
from orchestrator.app import build as _build
from orchestrator import cli
from orchestrator.app.runner import FmuMismatchError, fmu_paths, run_scenario
from orchestrator.app.scenario import load_scenario


def _run(fmu_dir, out):
    sc = load_scenario("case1").with_overrides({"run": {"duration": 3.0}})
    res = run_scenario(sc, out, fmu_dir=fmu_dir, progress=False)
    assert res.status == "completed", res.message
    return (out / "timeseries.csv").read_bytes()


def test_fmus_run_their_own_physics_not_the_checkouts(fmu_dir, tmp_path, monkeypatch):
    before = _run(fmu_dir, tmp_path / "a")
    pkg = _build.fmu_package(fmu_dir / "TlpHull.fmu")
    assert pkg == _build.package_name()
    # the package that ran is the FMU's own, imported from an extracted FMU, not the checkout
    assert pkg in sys.modules and "resources" in Path(sys.modules[pkg].__file__).parts

    def sabotaged(*args, **kwargs):
        raise AssertionError("an FMU ran the checkout's physics")
    monkeypatch.setattr(fmus.hull.pitch_dynamics, "hull_step", sabotaged)
    monkeypatch.setattr(fmus.tendon.beam, "beam_step", sabotaged)
    monkeypatch.setattr(fmus.waves.wave_field, "kinematics_kernel", sabotaged)
    # and a physics constant: the hull's pitch inertia about the hinge, a thousand times larger
    monkeypatch.setattr(fmus.hull.properties.HullProperties, "inertia_hinge",
                        property(lambda p: 1e3 * (p.inertia_cm + p.mass * p.cm_height**2)))
    after = _run(fmu_dir, tmp_path / "b")
    assert after == before


def test_fmus_for_another_node_count_are_refused(tmp_path, capsys):
    other = _build.build_all(tmp_path / "n20", _build.BuildConfig(tendon_nodes=20), only=["waves", "hull", "beam"],
                             log=lambda *_: None)
    sc = load_scenario("case1").with_overrides({"run": {"duration": 1.0}})
    with pytest.raises(FmuMismatchError, match=r"has 20 nodes but the scenario has build.tendon_nodes = 50"):
        run_scenario(sc, None, fmu_dir=other["waves"].parent, progress=False)
    code = cli.main(["run", "case1", "--duration", "1", "--fmu-dir", str(other["waves"].parent),
                     "--out", str(tmp_path / "r"), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "build.tendon_nodes = 50" in err[0]


def test_fmus_from_other_sources_are_refused(fmu_dir, tmp_path):
    """An FMU whose physics package is of another source version (renamed here, as a build of other
    sources would name it) is refused with the command that rebuilds it."""
    d = tmp_path / "old"
    d.mkdir()
    own = _build.package_name()
    for f in fmu_dir.glob("*.fmu"):
        with zipfile.ZipFile(f) as zin, zipfile.ZipFile(d / f.name, "w") as zout:
            for item in zin.infolist():
                zout.writestr(item.filename.replace(own, "tlp_fmus_000000000000"), zin.read(item.filename))
    sc = load_scenario("case1").with_overrides({"run": {"duration": 1.0}})
    with pytest.raises(FmuMismatchError, match="other sources .*tlp_fmus_000000000000.*rebuild with 'tlp-cosim build"):
        run_scenario(sc, None, fmu_dir=d, progress=False)


def test_a_missing_fmu_dir_is_refused(tmp_path):
    sc = load_scenario("case1").with_overrides({"run": {"duration": 1.0}})
    with pytest.raises(FileNotFoundError, match="no such folder"):
        run_scenario(sc, None, fmu_dir=tmp_path / "nowhere", progress=False)


def test_the_kernel_cache_of_an_fmu_is_found_from_its_archive(fmu_dir, tmp_path, monkeypatch):
    """The master tells a user that the first run compiles: it finds the FMUs' cache folder from the
    archive by the rule fmus/common/jit.py names it with."""
    _run(fmu_dir, tmp_path / "a")            # compiled (or loaded) by now
    assert _build.kernels_cached(fmu_dir / "TlpHull.fmu")
    monkeypatch.setenv("TLP_COSIM_CACHE_DIR", str(tmp_path / "empty"))
    assert not _build.kernels_cached(fmu_dir / "TlpHull.fmu")


def test_fmus_of_two_builds_and_late_loads_share_one_process(tmp_path, monkeypatch):
    """Two builds (their packages named after two source hashes) run in one process, each with its
    own adapter and package; and an FMU loaded after the others of its build were freed (their
    extraction folders removed) still finds every module of its package."""
    a = _build.build_all(tmp_path / "a", log=lambda *_: None)
    monkeypatch.setattr(_build, "source_hash", lambda: "f" * 64)     # another version of the sources
    b = _build.build_all(tmp_path / "b", log=lambda *_: None)
    monkeypatch.undo()
    assert _build.fmu_package(b["hull"]) == "tlp_fmus_ffffffffffff" != _build.fmu_package(a["hull"])
    from orchestrator.engine.cosimulation import CoSimulation
    sc = load_scenario("case1").with_overrides({"run": {"duration": 1.0}})
    for d in (a, b):
        for model in ("beam", "spring"):      # the spring FMU loads after the beam run freed its FMUs
            res = CoSimulation(sc.with_overrides({"tendon": {"model": model}}),
                               fmu_paths(d["waves"].parent, model), None, progress=False).run()
            assert res.status == "completed", res.message
    assert "tlp_fmus_ffffffffffff" in sys.modules and _build.package_name() in sys.modules


def test_builds_of_two_sizes_share_one_process(fmu_dir, tmp_path):
    """The same sources built for 50 and for 20 tendon nodes: each FMU instantiates with its own size
    (the sizes are the defaults of the adapter's class, so the adapters must not be shared)."""
    small = _build.build_all(tmp_path / "n20", _build.BuildConfig(tendon_nodes=20), log=lambda *_: None)
    from orchestrator.engine.cosimulation import CoSimulation
    for d, n in ((fmu_dir, 50), (small["waves"].parent, 20), (fmu_dir, 50)):
        sc = load_scenario("case1").with_overrides({"run": {"duration": 1.0, "shape_interval": 0.5},
                                                    "build": {"tendon_nodes": n}})
        res = CoSimulation(sc, fmu_paths(d, "beam"), tmp_path / f"r{n}", progress=False).run()
        assert res.status == "completed", res.message
        shape = np.genfromtxt(tmp_path / f"r{n}" / "tendon_shape.csv", delimiter=",", names=True)
        assert int(shape["node"].max()) == n
        assert shape["height_m"][shape["node"] == n].min() > 469.0     # the top node is at the top


def test_the_same_sources_build_again_after_their_fmus_ran_in_this_process(built_fmus, tmp_path):
    """An FMU leaves its adapter module in ``sys.modules`` under the name the next build of the same
    sources imports; pythonfmu then rewrote the wrong line of the script (a SyntaxError) until the
    build dropped that module first."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    from orchestrator.app.runner import check_fmu_files
    path = str(built_fmus["waves"])
    md = read_model_description(path)
    # plain fmpy, as another importer: its extraction folder (with the script) stays on sys.path
    f = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="loaded_first")
    f.instantiate()
    f.fmi2FreeInstance(f.component)
    again = _build.build_all(tmp_path / "again", log=lambda *_: None)
    check_fmu_files(again)
    assert _build.fmu_package(again["waves"]) == _build.fmu_package(built_fmus["waves"])
