"""The examples run as a user would run them, and check what they say they check."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]


@pytest.mark.slow
def test_the_quickstart_runs_and_meets_its_closed_form(tmp_path, built_fmus):
    env = {**os.environ, "TLP_COSIM_CACHE_DIR": str(tmp_path / "cache")}
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "quickstart.py"), str(tmp_path / "out")],
                       capture_output=True, text=True, env=env, timeout=900, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "closed form" in r.stdout and (tmp_path / "out" / "sea" / "results.nc").is_file()
    assert (tmp_path / "out" / "sea" / "summary.png").stat().st_size > 10000
