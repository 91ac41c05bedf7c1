"""Bad input and faults at the command line: one line and exit 2 for what the user can fix, a run's own
rows and nothing else's, interrupted runs that say so, ensembles that never mix up results
(docs/reliability.md has the table of what each test shows)."""
import json
import shutil
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

from orchestrator.app.scenario import load_scenario
from orchestrator.campaigns.ensemble import MAX_REALISATIONS, SetupError, expand, parse_list, run_ensemble

ROOT = Path(__file__).resolve().parents[1]


def cli(*args, cwd=None, timeout=300):
    return subprocess.run([sys.executable, "-m", "orchestrator.cli", *args], capture_output=True, text=True,
                          cwd=cwd or ROOT, timeout=timeout)


@pytest.fixture(scope="module")
def broken_dir(tmp_path_factory, fmu_dir):
    """FMUs that open and describe themselves, but whose hull cannot be instantiated (its script
    raises on import): a fault of the setup, found only when the FMU is loaded."""
    d = tmp_path_factory.mktemp("broken")
    for f in fmu_dir.glob("*.fmu"):
        shutil.copy(f, d / f.name)
    hull = d / "TlpHull.fmu"
    with zipfile.ZipFile(fmu_dir / "TlpHull.fmu") as zin, zipfile.ZipFile(hull, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename.startswith("resources/tlp_hull_fmu_") and item.filename.endswith(".py"):
                data = b"raise ImportError('broken on purpose')\n"
            zout.writestr(item, data)
    shutil.copy(fmu_dir / "build-info.json", d / "build-info.json")
    return d


@pytest.fixture()
def files(tmp_path, fmu_dir):
    (tmp_path / "a_file").write_text("")
    (tmp_path / "string.toml").write_text("[hull]\nmass = 'heavy'\n")
    (tmp_path / "list.toml").write_text("[waves]\nHs = [9]\n")
    (tmp_path / "longname.toml").write_text(f"[scenario]\nname = '{'n' * 300}'\n")
    (tmp_path / "nonutf8.toml").write_bytes(b"[scenario]\ndescription = '\xff'\n")
    good = (fmu_dir / "TlpHull.fmu").read_bytes()
    for name, data in (("trunc", good[: len(good) // 2]), ("notzip", b"hello")):
        d = tmp_path / name
        shutil.copytree(fmu_dir, d)
        (d / "TlpHull.fmu").write_bytes(data)
    return tmp_path


BAD = [
    (["run", "case1", "--duration", "inf"], "run.duration = inf s is not finite"),
    (["run", "case1", "--duration", "0.01"], "run.macro_step = 0.05 s is longer than the run"),
    (["run", "case1", "--dt", "0.03", "--duration", "0.9"], "run.output_interval = 0.1 s cannot be honoured"),
    (["run", "case1", "--seed", "4294967297"], "waves.seed = 4294967297 is out of range"),
    (["run", "{d}/string.toml"], "hull.mass = 'heavy' is not a number"),
    (["run", "{d}/list.toml"], "waves.Hs = [9] is not a number"),
    (["run", "{d}/longname.toml"], "scenario.name = 'nnnn"),
    (["run", "{d}/nonutf8.toml"], "nonutf8.toml: not UTF-8 text"),
    (["run", "case1", "--fmu-dir", "{d}/trunc", "--duration", "1"], "TlpHull.fmu: not an FMU"),
    (["run", "case1", "--fmu-dir", "{d}/notzip", "--duration", "1"], "TlpHull.fmu: not an FMU"),
    (["run", "case1", "--fmu-dir", "{d}/nowhere"], "--fmu-dir {d}/nowhere: no such folder"),
    (["run", "case1", "--duration", "1", "--out", "{d}/a_file"], "result folder {d}/a_file: cannot be written"),
    (["run", "case1", "--duration", "1", "--out", "{d}/a_file/x"], "result folder {d}/a_file/x: cannot be written"),
    (["modes", "case1", "--json", "{d}"], "--json {d}: not a file in an existing folder"),
    (["ensemble", "case1", "--seeds", "1-"], "--seeds '1-': range '1-' is not two integers a-b"),
    (["ensemble", "case1", "--seeds", "1-1000000000"], f"more than {MAX_REALISATIONS} values"),
    (["ensemble", "case1", "--seeds", "x"], "--seeds 'x': 'x' is not an integer"),
    (["ensemble", "case1", "--seeds", "1", "--hs", "nan"], "--hs 'nan': 'nan' is not finite"),
    (["export-ssp", "case1", "--dt", "5"], "--dt 5.0: the step must be in (0, 1] s"),
    # numerical blow-ups are not reported as physics: an explicit exchange of loop gain 306 once ended as
    # "tendon slack", and a Newton without correctors accepted residuals of 3.4e9 N
    (["run", "case1", "--duration", "1", "--coupling", "explicit-hull-motion"],
     "run.coupling = 'explicit-hull-motion': its loop gain at run.macro_step = 0.05 s is"),
    (["run", "case1", "--duration", "1", "--coupling", "explicit-jacobi-hull-motion"], "(> 1: the explicit exchange diverges"),
    (["run", "case1", "--duration", "1", "--iterations", "0"], "run.coupling_iterations = 0 is out of range"),
    # a key the chosen solver does not read: refused, not accepted and ignored
    (["run", "case1", "--duration", "1", "--solver", "monolithic", "--coupling", "ijcsa"],
     "run.coupling = 'ijcsa' is not used by the monolithic reference (--solver monolithic)"),
    (["run", "case1", "--duration", "1", "--solver", "monolithic", "--shape-interval", "0.1"],
     "run.shape_interval = 0.1 is not used by the monolithic reference"),
]


@pytest.mark.parametrize("args,expect", BAD, ids=[" ".join(a[:3]) + f" #{i}" for i, (a, _) in enumerate(BAD)])
def test_bad_input_is_one_line_and_exit_2(args, expect, files, fmu_dir):
    args = [a.format(d=files) for a in args]
    if args[0] == "run" and "--fmu-dir" not in args:
        args += ["--fmu-dir", str(fmu_dir)]
    r = cli(*args, "--out", str(files / "out")) if args[0] in ("run", "ensemble") and "--out" not in args \
        else cli(*args)
    # the one-time compile notice of a fresh kernel cache may come first (the coupling cases load the FMUs)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip() and not ln.startswith("compiling the physics kernels")]
    assert r.returncode == 2, r.stderr
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert expect.format(d=files) in lines[0], lines[0]
    assert not (files / "out" / "timeseries.csv").exists()


def test_lists_are_bounded_before_they_are_expanded():
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="more than"):
        parse_list("0-2000000000", int, "--seeds")
    assert time.perf_counter() - t0 < 1.0       # counted, never built
    assert parse_list("1-3,7", int) == [1, 2, 3, 7]


def test_a_refused_or_broken_rerun_never_loses_the_earlier_results_or_a_users_files(tmp_path, broken_dir, fmu_dir):
    out = tmp_path / "out"
    out.mkdir()
    (out / "timeseries.csv").write_text("time_s,hull_surge_m\n0,1\n0.1,2\n")
    (out / "tendon_shape.csv").write_text("old\n")
    # files this tool did not write: refused, named, and left as they were, --overwrite or not
    for extra in ((), ("--overwrite",)):
        r = cli("run", "case1", "--duration", "1", "--quiet", "--fmu-dir", str(fmu_dir), "--out", str(out), *extra)
        assert r.returncode == 2 and "tendon_shape.csv, timeseries.csv, which this tool did not write" in r.stderr, \
            r.stderr
        assert (out / "timeseries.csv").read_text().startswith("time_s,hull_surge_m\n0,1")
    # a run of ours, then reruns that cannot start: the earlier results stay whole
    ours = tmp_path / "ours"
    assert cli("run", "case1", "--duration", "1", "--quiet", "--no-figure", "--fmu-dir", str(fmu_dir), "--out",
               str(ours)).returncode == 0
    before = {p.name: p.read_bytes() for p in ours.iterdir()}
    truncated = tmp_path / "truncated"
    shutil.copytree(fmu_dir, truncated)
    hull = truncated / "TlpHull.fmu"
    hull.write_bytes(hull.read_bytes()[:1000])
    for bad in (tmp_path / "no-such-folder", truncated):
        r = cli("run", "case1", "--duration", "2", "--quiet", "--fmu-dir", str(bad), "--out", str(ours), "--overwrite")
        assert r.returncode == 2, r.stderr
        assert {p.name: p.read_bytes() for p in ours.iterdir()} == before
    assert not list(tmp_path.glob(".ours.partial-*"))          # nothing left beside it
    # FMUs that open but will not load: found only when loaded, still before anything is replaced
    r = cli("run", "case1", "--duration", "1", "--quiet", "--fmu-dir", str(broken_dir), "--out", str(ours), "--overwrite")
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert "broken on purpose" in lines[0] and "the earlier results in" in lines[0] and "are kept" in lines[0]
    assert {p.name: p.read_bytes() for p in ours.iterdir()} == before


def test_realisations_are_identified_by_their_resolved_scenario():
    base = load_scenario("case1")
    folders = {r.folder for b in (base, base.with_overrides({"run": {"duration": 300.0}}),
                                  base.with_overrides({"run": {"macro_step": 0.025}}),
                                  base.with_overrides({"run": {"forcing": "hull"}}),
                                  base.with_overrides({"build": {"tendon_nodes": 40}}),
                                  base.with_overrides({"hull": {"CD": 0.8}})) for r in expand(b, [1])}
    assert len(folders) == 6                     # one tag, six results
    assert expand(base, [1])[0].folder == expand(load_scenario("case1"), [1])[0].folder
    assert base.with_overrides({"scenario": {"description": "a note"}}).identity() == base.identity()


@pytest.mark.slow
def test_an_ensemble_rerun_with_other_settings_reuses_nothing_and_retries_failures(tmp_path, fmu_dir):
    out, quiet = tmp_path / "ens", (lambda *_: None)
    short = load_scenario("case1").with_overrides({"run": {"duration": 10.0}, "hull": {"max_pitch": 0.01}})
    reals = expand(short, [1], [0.5, 9.0])        # Hs 9 m breaks max_pitch = 0.01 rad within 8 s
    info = run_ensemble(reals, out, workers=1, transient=0.0, fmu_dir=fmu_dir, log=quiet)
    assert (info["completed"], info["failed"], info["skipped"]) == (1, 1, 0)
    info = run_ensemble(reals, out, workers=1, transient=0.0, fmu_dir=fmu_dir, log=quiet, retry_failed=False)
    assert (info["skipped"], info["ran"]) == (2, 0)
    info = run_ensemble(reals, out, workers=1, transient=0.0, fmu_dir=fmu_dir, log=quiet)
    assert (info["skipped"], info["ran"], info["retried"]) == (1, 1, 1)
    longer = expand(short.with_overrides({"run": {"duration": 11.0}}), [1], [0.5, 9.0])
    info = run_ensemble(longer, out, workers=1, transient=0.0, fmu_dir=fmu_dir, log=quiet)
    assert (info["skipped"], info["ran"]) == (0, 2)
    rows = [json.loads(p.read_text()) for p in (out / "runs").glob("*/summary.json")]
    assert len(rows) == 4 and {r["scenario_sha256"] for r in rows} == \
        {r.scenario.identity() for r in reals + longer}
    # another --transient: no new run, but no statistic labelled with a cut it was not computed with
    info = run_ensemble(longer, out, workers=1, transient=3.0, fmu_dir=fmu_dir, log=quiet, retry_failed=False)
    assert (info["ran"], info["resummarised"]) == (0, 2)
    for r in longer:
        row = json.loads((out / "runs" / r.folder / "summary.json").read_text())
        assert row["transient_s"] == 3.0
        if row["status"] == "completed":
            assert row["window_s"] == pytest.approx(11.0 - 3.0, abs=0.2)
    # another block: the extremes' blocks are cut again from the kept series; the failed run's last
    # block is a lower bound
    info = run_ensemble(longer, out, workers=1, transient=3.0, fmu_dir=fmu_dir, log=quiet, retry_failed=False,
                        block=2.0)
    assert (info["ran"], info["resummarised"], info["block_s"]) == (0, 2, 2.0)
    for r in longer:
        row = json.loads((out / "runs" / r.folder / "summary.json").read_text())
        e = row["extremes"]["surge_max"]
        assert row["block_s"] == e["block_s"] == 2.0
        if row["status"] == "completed":
            assert len(e["blocks"]) == 4 and not e["blocks_censored_last"]
            assert max(e["blocks"]) == e["maximum"] == pytest.approx(row["surge_m_max"])
        else:
            assert e["blocks_censored_last"] and e["maximum_censored"]


@pytest.mark.slow
def test_a_setup_fault_stops_the_ensemble_and_records_nothing(tmp_path, broken_dir):
    out = tmp_path / "ens"
    reals = expand(load_scenario("case1").with_overrides({"run": {"duration": 2.0}}), [1, 2, 3])
    with pytest.raises(SetupError, match="broken on purpose"):
        run_ensemble(reals, out, workers=1, transient=0.0, fmu_dir=broken_dir, log=lambda *_: None)
    assert not list((out / "runs").glob("*/summary.json"))
    r = cli("ensemble", "case1", "--seeds", "1-3", "--duration", "2", "--transient", "0", "--workers", "1",
            "--fmu-dir", str(broken_dir), "--out", str(out))
    lines = [ln for ln in r.stderr.splitlines() if ln.strip() and not ln.startswith("ensemble:")]
    assert r.returncode == 2 and len(lines) == 1 and "broken on purpose" in lines[0], r.stderr


@pytest.mark.slow
def test_an_unreachable_scheduler_is_one_line(tmp_path, fmu_dir):
    r = cli("ensemble", "case1", "--seeds", "1", "--duration", "2", "--transient", "0", "--fmu-dir", str(fmu_dir),
            "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "e"))
    lines = [ln for ln in r.stderr.splitlines() if ln.strip() and not ln.startswith("ensemble:")]
    assert r.returncode == 2 and len(lines) == 1 and "--scheduler tcp://127.0.0.1:9: cannot connect" in lines[0]


@pytest.mark.slow
def test_ctrl_c_always_stops_as_interrupted_with_the_rows_kept(tmp_path, fmu_dir):
    for k in range(3):
        out = tmp_path / f"run{k}"
        proc = subprocess.Popen([sys.executable, "-m", "orchestrator.cli", "run", "case1", "--duration", "300",
                                 "--quiet", "--fmu-dir", str(fmu_dir), "--out", str(out)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
        t0 = time.time()
        # the run writes into a private folder beside --out until it stops
        while not [p for p in tmp_path.glob(f".run{k}.partial-*/timeseries.csv") if p.stat().st_size > 4000]:
            assert proc.poll() is None and time.time() - t0 < 120, proc.communicate()
            time.sleep(0.05)
        time.sleep(0.1 * k)                       # at another point of a step each time
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
        assert proc.returncode == 130, err
        assert "interrupted by SIGINT" in err and "kept in" in err
        doc = json.loads((out / "run.json").read_text())
        assert doc["status"] == "interrupted"
        d = np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)
        assert 0 < d["time_s"][-1] <= doc["end_time_s"] + 1e-9
        assert np.all(np.isfinite(d["hull_surge_m"]))


@pytest.mark.slow
def test_two_builds_into_one_folder_at_once_both_succeed(tmp_path):
    from orchestrator.app.runner import check_fmu_files, fmu_paths
    out = tmp_path / "fmus"
    procs = [subprocess.Popen([sys.executable, "-m", "orchestrator.cli", "build", "--out", str(out)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT) for _ in range(2)]
    for p in procs:
        _, err = p.communicate(timeout=600)
        assert p.returncode == 0, err
    check_fmu_files(fmu_paths(out, "beam"))
    assert json.loads((out / "build-info.json").read_text())["fmus"]
    assert sorted(f.name for f in out.iterdir()) == sorted(
        [".tlp-cosim-manifest.json", "TlpHull.fmu", "TlpTendonBeam.fmu", "TlpTendonSpring.fmu", "TlpWaves.fmu",
         "build-info.json"])


def test_a_number_list_that_starts_with_a_minus_is_a_value(tmp_path, fmu_dir):
    """The README's `--elevation-at -100,0,100` exited 2 ("expected one argument"): argparse took the list
    for an option."""
    from orchestrator.cli import _glue_number_lists, main
    assert _glue_number_lists(["run", "case1", "--elevation-at", "-100,0,1e2"]) == ["run", "case1",
                                                                                 "--elevation-at=-100,0,1e2"]
    assert _glue_number_lists(["run", "--offset", "-5", "--quiet"]) == ["run", "--offset", "-5", "--quiet"]
    assert main(["run", "case1", "--duration", "0.5", "--elevation-at", "-100,0,100", "--fmu-dir", str(fmu_dir),
                 "--out", str(tmp_path / "r"), "--quiet", "--no-figure"]) == 0
    head = (tmp_path / "r" / "elevation.csv").read_text().splitlines()[0]
    assert head == "time_s,eta_y-100m_m,eta_y0m_m,eta_y100m_m"
