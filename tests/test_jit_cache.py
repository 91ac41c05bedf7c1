"""The compile cache of the kernels (fmus/common/jit.py): keyed on the source, shared by copies of the
package at other paths (every FMU importer extracts into a new folder), and optional.

Each case runs in a fresh process (the cache is set up at import) on a copy of the ``fmus``
package: the hull's pitch-equilibrium kernel path (hydrostatics) is compiled or loaded, and
numba's own counters say which.
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import fmus

pytestmark = pytest.mark.slow

PROBE = """
import json, os, sys
from fmus.common import jit
if os.environ.get("PROBE_FULL_DISK"):
    from numba.core import caching
    def full(self, key, data):
        raise OSError(28, "No space left on device")
    caching.IndexDataCacheFile.save = full
from fmus.hull.hydrostatics import buoyancy
buoyancy(500.0, 0.0, 1.0, 15.0, 30.0, 470.0, 0.1)
s = buoyancy.stats
print(json.dumps({"hits": sum(s.cache_hits.values()), "misses": sum(s.cache_misses.values()),
                  "status": jit.CACHE_STATUS, "dir": str(jit.CACHE_DIR), "hash": jit.SOURCE_HASH,
                  "healed": jit.HEALED}))
"""


def _copy(dest: Path) -> Path:
    shutil.copytree(Path(fmus.__file__).parent, dest / "fmus", ignore=shutil.ignore_patterns("__pycache__"))
    return dest


def _probe(pythonpath: Path, cache: str, **env) -> dict:
    import json
    env = {**os.environ, "PYTHONPATH": str(pythonpath), "TLP_COSIM_CACHE_DIR": cache, **env}
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, cwd=pythonpath)
    assert out.returncode == 0, out.stderr[-2000:]
    return {**json.loads(out.stdout.strip().splitlines()[-1]), "stderr": out.stderr}


def test_a_copy_at_another_path_loads_the_cache_of_the_first(tmp_path):
    cache = str(tmp_path / "cache")
    a = _probe(_copy(tmp_path / "a"), cache)
    b = _probe(_copy(tmp_path / "b"), cache)
    assert a["status"] == b["status"] == "cached"
    assert a["misses"] >= 1 and a["hits"] == 0        # compiled once...
    assert b["hits"] >= 1 and b["misses"] == 0        # ...and loaded from another folder
    assert a["dir"] == b["dir"]


def test_changed_sources_get_a_cache_of_their_own(tmp_path):
    cache = str(tmp_path / "cache")
    a = _probe(_copy(tmp_path / "a"), cache)
    changed = _copy(tmp_path / "c")
    # any change to any file of the package (here one that the probed kernel does not even use)
    f = changed / "fmus" / "tendon" / "spring.py"
    f.write_text(f.read_text() + "\n# changed\n")
    c = _probe(changed, cache)
    assert c["hash"] != a["hash"] and c["dir"] != a["dir"]
    assert c["hits"] == 0 and c["misses"] >= 1         # a stale cache never runs


def test_an_unwritable_cache_folder_compiles_and_runs(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    r = _probe(_copy(tmp_path / "a"), str(blocker / "cache"))
    assert r["status"].startswith("not cached")
    assert r["hits"] == 0                              # it ran, compiled in memory


@pytest.mark.parametrize("damage", ["index", "data"])
def test_a_damaged_cache_heals_itself_once_with_a_warning(damage, tmp_path):
    """A truncated or overwritten cache file once failed every later run (UnpicklingError, or a UTF-8
    error blaming the preset): now its entry is removed and compiled again, once, said so."""
    cache = str(tmp_path / "cache")
    pkg = _copy(tmp_path / "a")
    first = _probe(pkg, cache)
    assert first["misses"] >= 1 and not first["healed"]
    files = sorted(Path(first["dir"]).rglob("*.nbi" if damage == "index" else "*.nbc"))
    assert files
    for f in files:
        f.write_bytes(f.read_bytes()[:7] + b"\xff\xfe garbage")
    second = _probe(pkg, cache)
    assert second["misses"] >= 1 and second["hits"] == 0
    assert second["healed"] and "was damaged" in second["healed"][0], second
    assert "was damaged" in second["stderr"]          # the warning reaches the console
    third = _probe(pkg, cache)                         # healed: loaded again, no warning
    assert third["hits"] >= 1 and third["misses"] == 0 and not third["healed"]


def test_a_cache_that_cannot_store_a_kernel_runs_it_with_a_warning(tmp_path):
    """A full disk under the cache once failed every run at t = 0 inside the hull FMU."""
    r = _probe(_copy(tmp_path / "a"), str(tmp_path / "cache"), PROBE_FULL_DISK="1")
    assert r["status"] == "cached" and r["misses"] >= 1
    assert r["healed"] and "could not store" in r["healed"][0] and "No space left" in r["healed"][0]


def test_a_run_with_an_unwritable_kernel_cache_says_so(tmp_path, monkeypatch, fmu_dir):
    """A read-only cache once made every run compile again, about 10 times slower, without a word."""
    from orchestrator.app.runner import cache_unwritable, run_scenario
    from orchestrator.app.scenario import load_scenario
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    assert "is not writable" in cache_unwritable(blocker / "cache" / "numba")
    assert cache_unwritable(tmp_path / "ok" / "numba") == ""
    monkeypatch.setenv("TLP_COSIM_CACHE_DIR", str(blocker / "cache"))
    lines = []
    res = run_scenario(load_scenario("case1").with_overrides({"run": {"duration": 0.1}}), tmp_path / "run",
                       fmu_dir=fmu_dir, progress=False, log=lines.append)
    assert res.status == "completed"
    assert any(m.startswith("warning: ") and "compile their physics kernels again in every run" in m
               and "TLP_COSIM_CACHE_DIR" in m for m in lines), lines
