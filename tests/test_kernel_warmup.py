"""The first-use compile happens before the run, says so, and leaves the run nothing to compile: on an empty
kernel cache, warm_kernels compiles in child processes and every kernel a run then loads is in the
cache already (the run adds no cache entry of the FMUs' physics); a second call starts nothing."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("warmup")]


def _entries(cache: Path) -> set[str]:
    return {p.relative_to(cache).as_posix() for p in cache.rglob("*.nbi")}


def test_the_warm_up_compiles_every_kernel_the_run_needs_before_it(tmp_path, monkeypatch):
    from orchestrator.app import build as _build
    from orchestrator.app.runner import fmu_paths
    from orchestrator.app.scenario import load_scenario
    from orchestrator.app.warmup import DEFAULT_ESTIMATE_S, compile_estimate, warm_kernels
    monkeypatch.setenv("TLP_COSIM_CACHE_DIR", str(tmp_path / "cache"))
    fmus = _build.build_all(tmp_path / "fmus", log=lambda *_: None)
    paths = fmu_paths(fmus["waves"].parent, "beam")
    cache = _build.kernel_cache_dir(paths["hull"])
    assert str(cache).startswith(str(tmp_path)) and not _build.kernels_cached(paths["hull"])
    assert compile_estimate(cache.parent) == DEFAULT_ESTIMATE_S
    sc = load_scenario("case1").with_overrides({"run": {"duration": 2.0}})
    said = []
    took = warm_kernels(sc, paths, log=said.append, progress=False)
    assert took is not None and took > 0
    assert len(said) == 1 and said[0].startswith("compiling the physics kernels") and "about 30 s" in said[0]
    assert _build.kernels_cached(paths["hull"])
    assert compile_estimate(cache.parent) == pytest.approx(took, abs=0.1)
    before = _entries(cache)
    # the run, in a process of its own (this one may hold the FMUs' package compiled already)
    env = {**os.environ, "TLP_COSIM_CACHE_DIR": str(tmp_path / "cache")}
    proc = subprocess.run([sys.executable, "-m", "orchestrator", "run", "case1", "--duration", "2", "--fmu-dir",
                           str(fmus["waves"].parent), "--out", str(tmp_path / "run")], env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "compiling the physics kernels" not in proc.stderr + proc.stdout
    assert _entries(cache) == before, "the run compiled kernels the warm-up did not"
    assert warm_kernels(sc, paths, log=said.append) is None and len(said) == 1
