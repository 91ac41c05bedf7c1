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
import json, sys
from fmus.common import jit
from fmus.hull.hydrostatics import buoyancy
buoyancy(500.0, 0.0, 1.0, 15.0, 30.0, 470.0, 0.1)
s = buoyancy.stats
print(json.dumps({"hits": sum(s.cache_hits.values()), "misses": sum(s.cache_misses.values()),
                  "status": jit.CACHE_STATUS, "dir": str(jit.CACHE_DIR), "hash": jit.SOURCE_HASH}))
"""


def _copy(dest: Path) -> Path:
    shutil.copytree(Path(fmus.__file__).parent, dest / "fmus", ignore=shutil.ignore_patterns("__pycache__"))
    return dest


def _probe(pythonpath: Path, cache: str) -> dict:
    import json
    env = {**os.environ, "PYTHONPATH": str(pythonpath), "TLP_COSIM_CACHE_DIR": cache}
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True,
                         cwd=pythonpath)
    return json.loads(out.stdout.strip().splitlines()[-1])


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
