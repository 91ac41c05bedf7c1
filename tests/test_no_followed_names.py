"""No file the project writes into a result folder is written through a name planted there: every
temporary file is private (``mkstemp``: O_EXCL under an unpredictable name) and renamed into place, and
it takes the umask's mode."""
import json
import os
import stat

import pytest

from orchestrator.app.atomic import atomic_write, umask_mode, write_csv
from orchestrator.app.results import write_run_json
from orchestrator.app.runner import prepare_out_dir
from orchestrator.app.scenario import load_scenario
from orchestrator.engine.run_loop import RunResult


@pytest.mark.parametrize("planted", [".results.nc.tmp", ".run.json.tmp", ".write-test", ".summary.csv.tmp"])
def test_a_symlink_at_a_fixed_temporary_name_is_never_written_through(tmp_path, planted):
    target = tmp_path / "precious"
    target.write_text("mine")
    out = tmp_path / "out"
    out.mkdir()
    (out / planted).symlink_to(target)
    prepare_out_dir(out)
    sc = load_scenario("case1")
    write_run_json(out / "run.json", sc, RunResult("completed", out, 1.0, 0.1))
    write_csv(out / "summary.csv", [{"seed": 1}])
    atomic_write(out / "results.nc", lambda tmp: tmp.write_bytes(b"CDF"))
    assert target.read_text() == "mine"
    assert (out / planted).is_symlink()
    assert json.loads((out / "run.json").read_text())["status"] == "completed"
    assert (out / "summary.csv").read_text().split() == ["seed", "1"]


def test_an_atomic_write_that_fails_leaves_nothing_and_the_old_file_whole(tmp_path):
    p = tmp_path / "run.json"
    p.write_text("old")

    def broken(tmp):
        tmp.write_text("half")
        raise OSError("disk full")
    with pytest.raises(OSError):
        atomic_write(p, broken)
    assert p.read_text() == "old" and sorted(x.name for x in tmp_path.iterdir()) == ["run.json"]


def test_written_files_follow_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        p = atomic_write(tmp_path / "a.json", lambda tmp: tmp.write_text("{}"))
        assert stat.S_IMODE(p.stat().st_mode) == 0o644 == umask_mode()
    finally:
        os.umask(old)
