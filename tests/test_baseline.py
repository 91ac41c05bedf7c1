"""Results that a reorganisation of the code must leave identical, bit for bit.

``tests/data/baseline/`` holds what ``tests/data/record_baseline.py`` wrote: time series of Case 1
and Case 2 with both tendons and of Case 1 in a current, the explicit Jacobi exchange, the monolithic
reference, the SSP export and the quick reproduction's ``results.json``. It was recorded before the
code was reorganised into rooms (docs/architecture.md), which left every byte identical, and again
when the physics changed on purpose (the hull's added mass, the elevation at its waterline, the
current). The same commands run again here must give the same bytes; a change that is meant to alter
results re-records them (and says why). Exact equality holds on one machine and
one set of library versions: the comparison reports the first differing line either way.
"""
from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data"
BASE = DATA / "baseline"

_spec = importlib.util.spec_from_file_location("record_baseline", DATA / "record_baseline.py")
record = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(record)

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("baseline")]


@pytest.fixture(scope="module")
def produced(tmp_path_factory, built_fmus):
    out = tmp_path_factory.mktemp("baseline")
    record.produce(out, built_fmus["waves"].parent)
    return out


def _first_difference(a: str, b: str) -> str:
    la, lb = a.splitlines(), b.splitlines()
    for i, (x, y) in enumerate(zip(la, lb), start=1):
        if x != y:
            return f"line {i}:\n  recorded {x[:200]}\n  now      {y[:200]}"
    return f"{len(la)} lines recorded, {len(lb)} now"


@pytest.mark.parametrize("name", sorted(p.name for p in BASE.iterdir()))
def test_identical_to_the_recorded_baseline(produced, name):
    want = (BASE / name).read_text()
    got = (produced / name).read_text()
    if name.endswith(".json"):
        got = json.dumps(json.loads(got), indent=1, sort_keys=True)
    assert got == want, f"{name} differs from the recorded baseline at {_first_difference(want, got)}"


def test_the_baseline_covers_every_solver_path():
    names = {p.stem for p in BASE.iterdir()}
    assert {"case1-beam", "case1-spring", "case2-beam", "case2-spring", "case1-current", "light-hull-jacobi",
            "case1-monolithic", "ssp-case1", "ssp-case2", "reproduce-quick"} <= names
