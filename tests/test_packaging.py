"""Packaging and conventions: the version, `tlp-cosim show` and the example scenario with every key; a
non-editable install on the oldest Python the project allows builds FMUs with their whole
documentation, from any working folder."""
import glob
import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest

from orchestrator.app import toml_io
from orchestrator.app.build import FMU_INTROS, source_hash
from orchestrator.app.scenario import load_scenario, scenario_from_data
from orchestrator.app.schema import SECTIONS
from orchestrator.cli import main

ROOT = Path(__file__).parents[1]
EXAMPLE = ROOT / "examples" / "scenario_all_keys.toml"


def test_version_names_the_release_and_the_fmu_sources(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("tlp-cosim 0.") and source_hash()[:12] in out


def test_show_prints_the_resolved_scenario_that_reads_back_the_same(capsys, tmp_path):
    assert main(["show", "case2"]) == 0
    text = capsys.readouterr().out
    again = scenario_from_data(toml_io.loads(text), "shown")
    assert again.identity() == load_scenario("case2").identity()
    assert main(["show", "nonexistent-preset"]) == 2


def test_the_example_scenario_holds_every_key_with_its_unit_and_is_current(tmp_path):
    """examples/scenario_all_keys.toml is `tlp-cosim show case1 --annotated`: every key of every section,
    a comment with its unit where it has one; it loads, and it is regenerated when a default or a
    description changes (this test says so)."""
    text = EXAMPLE.read_text()
    data = toml_io.loads(text)
    assert {s: set(v) for s, v in data.items()} == {s: {p.name for p in ps} for s, ps in SECTIONS.items()}
    for section, params in SECTIONS.items():
        for p in params:
            if p.unit:
                line = next(x for x in text.splitlines() if x.startswith(f"{p.name} = ") and f"[{p.unit}]" in x)
                assert line
    assert load_scenario(str(EXAMPLE)).identity() == load_scenario("case1").identity()
    out = tmp_path / "again.toml"
    assert main(["show", "case1", "--annotated", "--out", str(out)]) == 0
    assert out.read_text() == text, "regenerate: tlp-cosim show case1 --annotated --out examples/scenario_all_keys.toml"


def _oldest_python():
    """A Python 3.10 that runs (a pyenv shim may exist without its version selected)."""
    for cand in [*sorted(glob.glob(os.path.expanduser("~/.pyenv/versions/3.10*/bin/python"))), shutil.which("python3.10")]:
        if cand and subprocess.run([cand, "-c", "import sys; assert sys.version_info[:2] == (3, 10)"],
                                   capture_output=True).returncode == 0:
            return cand
    return None


@pytest.mark.slow
def test_a_non_editable_install_on_python_310_builds_documented_fmus_and_runs_from_any_folder(tmp_path):
    """`pip install .` (not editable) into a fresh Python 3.10 environment: `tlp-cosim build`, run from
    a folder outside the checkout, writes FMUs whose documentation holds the "What it models"
    section (package data), and a short run completes there."""
    py = _oldest_python()
    if py is None:
        pytest.skip("no Python 3.10 on this machine (the project allows 3.10: requires-python >= 3.10)")
    venv = tmp_path / "venv"
    subprocess.run([py, "-m", "venv", str(venv)], check=True)
    pip = subprocess.run([str(venv / "bin" / "pip"), "install", "-q", str(ROOT)], capture_output=True, text=True,
                         timeout=900)
    assert pip.returncode == 0, pip.stderr[-3000:]
    work = tmp_path / "elsewhere"
    work.mkdir()
    cli = str(venv / "bin" / "tlp-cosim")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    r = subprocess.run([cli, "build", "--out", "fmus"], cwd=work, capture_output=True, text=True, env=env, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    for name, model in (("hull", "TlpHull"), ("beam", "TlpTendonBeam"), ("spring", "TlpTendonSpring"),
                        ("waves", "TlpWaves")):
        with zipfile.ZipFile(work / "fmus" / f"{model}.fmu") as z:
            page = z.read("documentation/index.html").decode()
        intro = (FMU_INTROS / f"{name}.html").read_text().strip()
        assert intro and intro in page, name
    r = subprocess.run([cli, "run", "light-hull", "--duration", "2", "--fmu-dir", "fmus", "--out", "run"], cwd=work,
                       capture_output=True, text=True, env=env, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    assert (work / "run" / "timeseries.csv").is_file()
    v = subprocess.run([cli, "--version"], capture_output=True, text=True, env=env)
    assert "Python 3.10" in v.stdout


def test_built_fmus_follow_the_umask(built_fmus):
    """Built under the suite's umask, the FMUs and build-info.json have the mode an ordinary file would:
    not mkstemp's 0600."""
    import stat
    from orchestrator.app.atomic import umask_mode
    folder = built_fmus["waves"].parent
    for p in [*built_fmus.values(), folder / "build-info.json"]:
        assert stat.S_IMODE(p.stat().st_mode) == umask_mode(), p


def test_a_build_into_the_source_package_is_refused_and_only_sources_are_packed(tmp_path):
    """A build folder inside fmus/ would be copied into every later build's FMUs (each carrying the
    earlier ones): refused before anything is written. What the copy takes is the Python sources and
    the documentation intros, never an FMU or another file lying beside them."""
    from orchestrator.app.build import FMUS_DIR, _not_sources, build_all
    target = FMUS_DIR / "tendon" / "my-build"
    with pytest.raises(ValueError, match=r"inside the FMUs' source package"):
        build_all(target, log=lambda *_: None)
    assert not target.exists()
    names = ["beam.py", "TlpTendonBeam.fmu", "build-info.json", "notes.txt", "__pycache__", ".building-x", "sub"]
    (tmp_path / "sub").mkdir()
    assert _not_sources(str(tmp_path), names) == {"TlpTendonBeam.fmu", "build-info.json", "notes.txt", "__pycache__",
                                                  ".building-x"}
    assert _not_sources(str(FMU_INTROS), ["hull.html", "x.fmu"]) == {"x.fmu"}


def test_a_damaged_cached_fmu_is_rebuilt_once_and_said_so(tmp_path):
    """A cached FMU overwritten (by export-ssp --out, by hand) or truncated was used as it was by every
    later run: build-info.json keeps each FMU's SHA-256, and the next run rebuilds it, saying why."""
    import json as _json

    from orchestrator.app.build import BuildConfig, file_sha256
    from orchestrator.app.runner import ensure_fmus
    lines = []
    out = ensure_fmus(BuildConfig(), base=tmp_path, log=lines.append)
    assert lines and "building FMUs" in lines[0] and "(" not in lines[0]
    hull = out / "TlpHull.fmu"
    hull.write_bytes(hull.read_bytes()[:1000])
    lines.clear()
    assert ensure_fmus(BuildConfig(), base=tmp_path, log=lines.append) == out
    assert "(TlpHull.fmu is damaged (its SHA-256 is not the one its build recorded))" in lines[0], lines
    assert file_sha256(hull) == _json.loads((out / "build-info.json").read_text())["sha256"]["TlpHull.fmu"]
    assert zipfile.is_zipfile(hull) and len(hull.read_bytes()) > 1000
    lines.clear()
    ensure_fmus(BuildConfig(), base=tmp_path, log=lines.append)
    assert lines == []                                 # healed: used as it is


def test_the_result_folder_the_docs_name_is_the_one_run_writes():
    """The README and docs/results.md name the folder of `tlp-cosim run case1 --duration 200`; its hash
    changes with any default, so the docs are held to it."""
    import re

    from orchestrator.app.runner import default_out_dir
    want = default_out_dir(load_scenario("case1").with_overrides({"run": {"duration": 200.0}}), "cosim").name
    root = Path(__file__).parents[1]
    for doc in ("README.md", "docs/results.md"):
        named = set(re.findall(r"case1_beam_all_hs9_seed1-[0-9a-f]{8}", (root / doc).read_text()))
        assert named == {want}, (doc, named, want)
