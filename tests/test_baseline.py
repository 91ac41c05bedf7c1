"""Results that a reorganisation of the code must leave identical, bit for bit.

``tests/data/baseline/`` holds what ``tests/data/record_baseline.py`` wrote: time series of Case 1
and Case 2 with both tendons and of Case 1 in a current, the explicit Jacobi exchange, the monolithic
reference, the SSP export and the quick reproduction's ``results.json``. It was recorded before the
code was reorganised into rooms (docs/architecture.md), which left every byte identical, and again
when the physics changed on purpose (the hull's added mass, the elevation at its waterline, the
current). The same commands run again here must give the same results; a change that is meant to
alter results re-records them (and says why).

Exact equality holds on one machine only: numba compiles the kernels for the host CPU, and another
instruction set (fused multiply-adds with AVX-512 against AVX2) changes the last bits. Measured
between the recording machine and another Xeon with the same library versions: the physical
columns within 6e-10 of each column's largest value, the coupling's residual columns (iteration
residuals at the round-off level) within 1e-5 of theirs, the numbers of results.json within 1e-9
relative or 1e-12 absolute (the energies of the highest modes, 1e-7, move most), the SSP files
byte for byte. So the comparison allows 1e-8 of the column's largest value for physical columns
(a change of the physics moves them by far more), 1e-3 (and 1e-8 absolute) for the residual
columns, and 1e-9 relative plus 1e-12 absolute for the numbers of JSON files; text files must be
identical. reproduce-quick.json was recorded again when the statistics' peak frequency of the
free-vibration runs was made the PSD peak above the decaying mean, as the peaks listed beside it
(0.01 Hz, the first bin, before; 0.1 Hz now). The SSP files were recorded again when the sea gained
its spectrum_table and elevation_series parameters (two empty String parameters per sea, nothing else),
and when the sea's choices became Integer codes (the same values, another type). The spring's runs and
reproduce-quick.json were recorded again when `auto` gave the spring the explicit tendon-motion exchange.
Everything was recorded again for the paper's reading of the hull's added mass and the hull whose faces
cross the surface (tests/data/record_baseline.py says what changed). Each failure names the first
line, column or key that differs.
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


RESIDUALS = ("joint_residual_m_s", "force_residual_N", "energy_residual_J")
RTOL_COLUMN, RTOL_RESIDUAL, ATOL_RESIDUAL, RTOL_JSON, ATOL_JSON = 1e-8, 1e-3, 1e-8, 1e-9, 1e-12


def _csv_difference(want: str, got: str) -> str | None:
    import io

    import numpy as np
    a = np.genfromtxt(io.StringIO(want), delimiter=",", names=True)
    b = np.genfromtxt(io.StringIO(got), delimiter=",", names=True)
    if a.dtype.names != b.dtype.names or a.shape != b.shape:
        return f"its columns or rows: {_first_difference(want, got)}"
    for c in a.dtype.names:
        scale = float(np.max(np.abs(a[c]))) or 1.0
        tol = RTOL_RESIDUAL * scale + ATOL_RESIDUAL if c in RESIDUALS else RTOL_COLUMN * scale
        bad = np.flatnonzero(np.abs(a[c] - b[c]) > tol)
        if bad.size:
            i = int(bad[0])
            return (f"column {c}, row {i + 1}: recorded {a[c][i]!r}, now {b[c][i]!r} (allowed {tol:.3g}, "
                    f"{bad.size} rows differ)")
    return None


def _json_difference(a, b, where="") -> str | None:
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            return f"{where or 'top'}: keys {sorted(set(a) ^ set(b))[:5]}"
        for k in a:
            d = _json_difference(a[k], b[k], f"{where}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{where}: {len(a)} items recorded, {len(b)} now"
        for i, (x, y) in enumerate(zip(a, b)):
            d = _json_difference(x, y, f"{where}[{i}]")
            if d:
                return d
        return None
    if isinstance(a, float) and isinstance(b, (int, float)) and not isinstance(b, bool):
        both_nan = a != a and b != b          # NaN (a quantity not resolved) is the same NaN
        ok = both_nan or a == b or abs(a - b) <= RTOL_JSON * max(abs(a), abs(b)) + ATOL_JSON
        return None if ok else f"{where}: recorded {a!r}, now {b!r}"
    return None if a == b else f"{where}: recorded {a!r}, now {b!r}"


@pytest.mark.parametrize("name", sorted(p.name for p in BASE.iterdir()))
def test_identical_to_the_recorded_baseline(produced, name):
    want = (BASE / name).read_text()
    got = (produced / name).read_text()
    if name.endswith(".csv"):
        diff = _csv_difference(want, got)
    elif name.endswith(".json"):
        diff = _json_difference(json.loads(want), json.loads(got))
    else:
        diff = None if got == want else _first_difference(want, got)
    assert diff is None, f"{name} differs from the recorded baseline at {diff}"


def test_the_baseline_covers_every_solver_path():
    names = {p.stem for p in BASE.iterdir()}
    assert {"case1-beam", "case1-spring", "case2-beam", "case2-spring", "case1-current", "light-hull-jacobi",
            "case1-monolithic", "ssp-case1", "ssp-case2", "reproduce-quick"} <= names
