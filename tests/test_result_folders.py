"""Result folders owned by the commands that wrote them (orchestrator/app/ownership.py): a manifest of
their files, one writer at a time, nothing of a user's replaced, no planted name followed."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from orchestrator.app.ownership import (MANIFEST, FolderBusyError, FolderLock, check_owned, publish, private_folder,
                                        read_manifest, write_manifest)
from orchestrator.app.runner import OutDirError
from orchestrator.app.scenario import load_scenario
from orchestrator.campaigns.ensemble import expand, run_ensemble

ROOT = Path(__file__).parents[1]


def test_one_lock_at_a_time_naming_its_holder_and_a_stale_one_taken_over(tmp_path):
    out = tmp_path / "out"
    with FolderLock(out, "first"):
        with pytest.raises(FolderBusyError, match=rf"in use by process {os.getpid()} on .*\(first, since"):
            FolderLock(out, "second").acquire()
    # released: free again, and no lock file left
    with FolderLock(out, "third"):
        pass
    assert not list(tmp_path.glob(".*lock"))
    # a lock whose process is gone (a killed command) is taken over, with a note
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    lock = FolderLock(out, "fourth")
    lock.path.write_text(json.dumps({"pid": int(dead.stdout), "host": os.uname().nodename, "command": "killed"}))
    with lock:
        assert lock.notes and "stale lock" in lock.notes[0] and "killed" in lock.notes[0]


def test_a_symlink_planted_at_the_lock_or_the_manifest_is_never_written_through(tmp_path):
    victim = tmp_path / "precious"
    victim.write_text("mine")
    out = tmp_path / "out"
    out.mkdir()
    lock = FolderLock(out)
    lock.path.symlink_to(victim)                 # an empty holder: taken over as a left-over, never opened
    with lock:
        pass
    assert victim.read_text() == "mine"
    (out / MANIFEST).symlink_to(victim)
    assert read_manifest(out) is None            # not ours: a symlink is never read as a manifest
    write_manifest(out, "run", ["run.json"])
    assert victim.read_text() == "mine" and not (out / MANIFEST).is_symlink()


def test_a_folder_is_checked_against_its_manifest(tmp_path):
    out = tmp_path / "out"
    assert check_owned(out, "run", ["run.json"]) is None                       # new
    out.mkdir()
    (out / "summary.csv").write_text("mine")
    with pytest.raises(OutDirError, match="holds summary.csv, which this tool did not write"):
        check_owned(out, "ensemble", ["summary.csv"])
    write_manifest(out, "ensemble", ["ensemble.json"])
    with pytest.raises(OutDirError, match="summary.csv would be replaced but this tool did not write it"):
        check_owned(out, "ensemble", ["summary.csv", "ensemble.json"])
    with pytest.raises(OutDirError, match="holds the results of 'ensemble', not of 'run'"):
        check_owned(out, "run", ["run.json"])
    write_manifest(out, "run", ["run.json"], identity="a")
    (out / "summary.csv").unlink()
    with pytest.raises(OutDirError, match="holds the results of another run"):
        check_owned(out, "run", ["run.json"], identity="b")
    assert check_owned(out, "run", ["run.json"], identity="b", overwrite=True)["identity"] == "a"


def test_publishing_replaces_only_the_tools_files_and_never_follows_a_planted_one(tmp_path):
    victim = tmp_path / "precious"
    victim.write_text("mine")
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("the user's")
    write_manifest(out, "run", ["run.json", "timeseries.csv", "summary.png"], identity="old")
    (out / "timeseries.csv").symlink_to(victim)    # planted where the tool's file was
    (out / "summary.png").write_text("old figure")
    tmp = private_folder(out)
    assert tmp.parent == out.parent and tmp.name.startswith(".out.partial-")
    (tmp / "run.json").write_text("{}")
    (tmp / "timeseries.csv").write_text("time_s\n0\n")
    publish(tmp, out, "run", "new")
    assert victim.read_text() == "mine"
    assert (out / "timeseries.csv").read_text() == "time_s\n0\n" and not (out / "timeseries.csv").is_symlink()
    assert not (out / "summary.png").exists()                      # the old run's, not written again
    assert (out / "notes.txt").read_text() == "the user's"
    assert read_manifest(out)["files"] == ["run.json", "timeseries.csv"] and not tmp.exists()


def test_ensemble_and_reproduce_never_write_over_a_users_files(tmp_path):
    from orchestrator.campaigns.reproduction import reproduce
    for name in ("summary.csv", "ensemble.json", "report.md", "statistics.csv"):
        out = tmp_path / name.replace(".", "_")
        out.mkdir()
        (out / name).write_text("mine")
        with pytest.raises(OutDirError, match=f"holds {name}, which this tool did not write"):
            if name in ("summary.csv", "ensemble.json"):
                run_ensemble(expand(load_scenario("case1"), [1]), out, workers=1, log=lambda *_: None)
            else:
                reproduce(out, quick=True, log=lambda *_: None)
        assert (out / name).read_text() == "mine" and sorted(p.name for p in out.iterdir()) == [name]


def _start(*args):
    return subprocess.Popen([sys.executable, "-m", "orchestrator.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=ROOT)


def _one_proceeds(procs, out):
    """Exactly one of two commands into ``out`` proceeds; the other is refused naming its process."""
    res = [(p.pid, *p.communicate(timeout=300), p.returncode) for p in procs]
    ok = [r for r in res if r[3] == 0]
    refused = [r for r in res if r[3] == 2]
    assert len(ok) == 1 and len(refused) == 1, res
    assert f"in use by process {ok[0][0]}" in refused[0][2], refused[0][2]
    return ok[0]


_WRITER = """
import sys, time
from pathlib import Path
from orchestrator.app.ownership import FolderLock, check_owned, private_folder, publish
out, me = Path(sys.argv[1]), sys.argv[2]
with FolderLock(out, "writer " + me):
    check_owned(out, "run", ["run.json", "data.bin"], identity=me, overwrite=True)
    tmp = private_folder(out)
    (tmp / "data.bin").write_bytes(me.encode() * 200000)
    time.sleep(0.5)
    (tmp / "run.json").write_text(me)
    publish(tmp, out, "run", me)
"""


def test_two_writers_started_at_once_20_times_one_proceeds_and_nothing_is_torn(tmp_path):
    """The lock's race itself, 20 times: two processes started at once take one folder's lock, write a
    1.2 MB file and publish it. One proceeds, the other is refused naming it, and the folder holds the
    winner's files whole."""
    for k in range(20):
        out = tmp_path / f"f{k}"
        procs = [subprocess.Popen([sys.executable, "-c", _WRITER, str(out), me], stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True, cwd=ROOT) for me in ("a", "b")]
        res = [(p.pid, *p.communicate(timeout=60), p.returncode) for p in procs]
        ok = [r for r in res if r[3] == 0]
        refused = [r for r in res if r[3] != 0]
        assert len(ok) == 1 and len(refused) == 1, res
        assert "FolderBusyError" in refused[0][2] and f"in use by process {ok[0][0]}" in refused[0][2]
        winner = (out / "run.json").read_text()
        assert (out / "data.bin").read_bytes() == winner.encode() * 200000
        assert read_manifest(out)["identity"] == winner
    assert not list(tmp_path.glob(".*.lock")) and not list(tmp_path.glob(".*partial*"))


@pytest.mark.slow
def test_two_runs_and_two_ensembles_into_one_folder_at_once(tmp_path, fmu_dir):
    """The commands themselves, 3 times each (the race itself is repeated 20 times above): two runs of
    different seas started at once into one folder, then two ensembles. One proceeds, the other is
    refused with the holder named, and nothing is torn: the time series is whole, of the winner's sea,
    and its run.json says completed."""
    for k in range(3):
        out = tmp_path / f"run{k}"
        procs = [_start("run", "case1", "--duration", "4", "--hs", str(hs), "--quiet", "--no-figure",
                        "--fmu-dir", str(fmu_dir), "--out", str(out)) for hs in (6, 9)]
        _one_proceeds(procs, out)
        doc = json.loads((out / "run.json").read_text())
        d = np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)
        assert doc["status"] == "completed" and d["time_s"][-1] == pytest.approx(4.0)
        assert np.all(np.isfinite(d["hull_surge_m"])) and np.all(d["top_tension_N"] > 0)
        assert read_manifest(out)["identity"].endswith(doc["scenario_sha256"])
    for k in range(3):
        out = tmp_path / f"ens{k}"
        procs = [_start("ensemble", "case1", "--seeds", str(s), "--duration", "4", "--transient", "1",
                        "--workers", "1", "--fmu-dir", str(fmu_dir), "--out", str(out)) for s in (1, 2)]
        _one_proceeds(procs, out)
        rows = (out / "summary.csv").read_text().splitlines()
        assert len(rows) == 2 and ",completed," in rows[1]
        assert len(list((out / "runs").glob("*/summary.json"))) == 1
    assert not list(tmp_path.glob(".*.lock")) and not list(tmp_path.glob(".*partial*"))


def test_a_symlink_at_every_name_a_run_writes_is_never_followed(tmp_path, fmu_dir):
    """A folder of a run, each of whose files (and the manifest, and the lock) is replaced by a symlink to
    a file of the user's: a rerun into it writes none of them through."""
    import orchestrator as tlp
    from orchestrator.app.runner import RESULT_FILES
    out = tmp_path / "out"
    first = tlp.run("case1", out, fmu_dir=fmu_dir, run={"duration": 2.0, "shape_interval": 0.5},
                    elevation_at=[0.0])
    sc = first.scenario
    names = read_manifest(out)["files"]
    assert set(names) == set(RESULT_FILES)
    victims = {}
    for n in names:
        victims[n] = tmp_path / f"victim-{n}"
        victims[n].write_text("mine")
        (out / n).unlink()
        (out / n).symlink_to(victims[n])
    lock = FolderLock(out)
    lock.path.symlink_to(tmp_path / "victim-lock")
    again = tlp.run(sc, out, fmu_dir=fmu_dir, elevation_at=[0.0])
    assert again.status == "completed"
    assert all(v.read_text() == "mine" for v in victims.values())
    assert not (tmp_path / "victim-lock").exists()
    assert not any((out / n).is_symlink() for n in names)


def test_a_folder_an_earlier_version_wrote_is_still_its_own(tmp_path):
    """Before manifests: a run folder whose run.json this tool wrote (its hash, versions and status) is
    adopted, so a rerun of the same scenario goes on and another is refused as another run; a folder
    whose run.json another tool wrote is not."""
    from orchestrator.app.api import check_out_dir
    sc = load_scenario("case1")
    out = tmp_path / "old"
    out.mkdir()
    (out / "timeseries.csv").write_text("time_s\n0\n")
    (out / "run.json").write_text(json.dumps({"status": "completed", "versions": {}, "solver": "cosimulation",
                                              "scenario_sha256": sc.identity()}))
    check_out_dir(out, sc)
    with pytest.raises(OutDirError, match="holds the results of another run"):
        check_out_dir(out, sc.with_overrides({"run": {"duration": 100.0}}))
    # a rerun into it replaces the earlier version's files, leaving none of them stale
    from orchestrator.app.ownership import publish
    from orchestrator.app.api import run_identity
    (out / "tendon_shape.csv").write_text("old rows\n")
    previous = check_out_dir(out, sc)
    tmp = private_folder(out)
    (tmp / "run.json").write_text("{}")
    publish(tmp, out, "run", run_identity(sc, "cosim"), previous=previous)
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "run.json"]
    (out / "run.json").write_text(json.dumps({"status": "done", "tool": "other"}))
    (out / MANIFEST).unlink()
    with pytest.raises(OutDirError, match="which this tool did not write"):
        check_out_dir(out, sc)


def test_damaged_result_files_are_named(tmp_path):
    """A run.json that holds a list, or is not JSON, and a timeseries.csv that is empty or has no time
    column: one message naming the file, not an internal error."""
    import orchestrator as tlp
    out = tmp_path / "r"
    out.mkdir()
    for text in ("[1, 2]", "not json", '{"a": 1}'):
        (out / "run.json").write_text(text)
        with pytest.raises(ValueError, match=r"run.json: not a run.json of this tool"):
            tlp.open_results(out)
    from orchestrator.app.result_dataset import read_timeseries
    for text in ("", "a,b\n1,2\n"):
        (out / "timeseries.csv").write_text(text)
        with pytest.raises(ValueError, match=r"timeseries.csv: not a time series of this tool"):
            read_timeseries(out)


def test_numpy_numbers_are_taken_as_the_numbers_they_are():
    import orchestrator as tlp
    sc = tlp.scenario("case1", waves={"seed": np.int64(5), "Hs": np.float64(6.0)})
    assert sc["waves"]["seed"] == 5 and type(sc["waves"]["seed"]) is int and sc["waves"]["Hs"] == 6.0


def test_build_and_the_exports_never_replace_a_users_file_and_follow_no_planted_name(tmp_path, fmu_dir):
    """`build --out`, `export-ssp --out` and `export-osp --out` once replaced a user's build-info.json, .ssp
    file or FMU of the same name without a word; now each replaces only what this tool wrote, and a
    symlink at one of its names is replaced, never written through."""
    from orchestrator.app import exports
    from orchestrator.app.build import build_all
    sc = load_scenario("case1").with_overrides({"run": {"duration": 1.0}})
    # build: a user's file at one of the build's names
    mine = tmp_path / "b"
    mine.mkdir()
    (mine / "build-info.json").write_text("mine")
    with pytest.raises(OutDirError, match=r"build-info.json would be replaced but this tool did not build it"):
        build_all(mine, log=lambda *_: None)
    assert (mine / "build-info.json").read_text() == "mine" and not (mine / "TlpHull.fmu").exists()
    # export-ssp: a user's file at --out is refused; its own export is replaced
    ssp = tmp_path / "s" / "case1.ssp"
    ssp.parent.mkdir()
    ssp.write_text("mine")
    with pytest.raises(OutDirError, match=r"exists and this tool did not write it"):
        exports.export_ssp(sc, ssp, fmu_dir, step=0.05)
    assert ssp.read_text() == "mine"
    again = tmp_path / "s" / "ours.ssp"
    exports.export_ssp(sc, again, fmu_dir, step=0.05)
    exports.export_ssp(sc, again, fmu_dir, step=0.05)
    import zipfile
    with zipfile.ZipFile(again) as z:
        assert {"SystemStructure.ssd", "resources/TlpHull.fmu"} <= set(z.namelist())
    # export-osp: a user's FMU in the folder is refused; a symlink planted at an FMU's name is replaced
    osp = tmp_path / "o"
    osp.mkdir()
    (osp / "TlpHull.fmu").write_text("mine")
    with pytest.raises(OutDirError, match=r"holds TlpHull.fmu, which this tool did not write"):
        exports.export_osp(sc, osp, fmu_dir, step=0.05)
    assert (osp / "TlpHull.fmu").read_text() == "mine"
    ours = tmp_path / "o2"
    exports.export_osp(sc, ours, fmu_dir, step=0.05)
    target = tmp_path / "target"
    target.write_text("keep")
    (ours / "TlpHull.fmu").unlink()
    (ours / "TlpHull.fmu").symlink_to(target)
    exports.export_osp(sc, ours, fmu_dir, step=0.05)
    assert target.read_text() == "keep" and not (ours / "TlpHull.fmu").is_symlink()
    assert sorted(p.name for p in ours.iterdir()) == [MANIFEST, "OspSystemStructure.xml", "TlpHull.fmu",
                                                      "TlpTendonBeam.fmu", "TlpWaves.fmu"]
    with pytest.raises(OutDirError, match=r"the folder of the FMUs it would copy"):
        exports.export_osp(sc, fmu_dir, fmu_dir, step=0.05)


def test_plot_never_draws_over_a_figure_this_tool_did_not_write(tmp_path, fmu_dir):
    """`tlp-cosim plot FOLDER` on a copy of a run's files once replaced a user's own summary.png there.
    It draws into a folder a run owns (under its lock, listing the figure in its manifest), or into a
    copy without one of its figures, and names a figure it did not write."""
    import shutil

    import orchestrator as tlp
    run = tmp_path / "run"
    tlp.run("case1", run, fmu_dir=fmu_dir, figure=False, run={"duration": 1.0})
    assert "summary.png" not in read_manifest(run)["files"]
    assert tlp.open_results(run).plot() == run / "summary.png"
    assert "summary.png" in read_manifest(run)["files"]            # a later --overwrite may replace it
    copy = tmp_path / "copy"
    copy.mkdir()
    for name in ("run.json", "timeseries.csv"):
        shutil.copy(run / name, copy / name)
    (copy / "summary.png").write_text("mine")
    with pytest.raises(OutDirError, match=r"copy/summary.png: exists and this tool did not write it"):
        tlp.open_results(copy).plot()
    assert (copy / "summary.png").read_text() == "mine"
    assert tlp.open_results(copy).plot(tmp_path / "elsewhere.png").is_file()      # a file given is the user's say
    (copy / "summary.png").unlink()
    assert tlp.open_results(copy).plot() == copy / "summary.png"
