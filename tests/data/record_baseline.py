"""Record the results that a restructuring of the code must leave identical, bit for bit.

    python tests/data/record_baseline.py [--out tests/data/baseline]

Runs through the command line only (so that the script outlives any reorganisation of the
modules): Case 1 and Case 2 (at Hs 2 m, where its hull lasts) with the beam and the spring tendon
over 60 s, Case 1 in a current, the explicit Jacobi exchange and the monolithic reference over 20 s,
the quick reproduction's ``results.json`` and the SSP export of both cases.
``tests/test_baseline.py`` runs the same commands and compares. Re-record (and say why in the
commit) only when a change is meant to alter results. Recorded before the reorganisation into rooms
(which left them identical), and again for the hull's added mass, the elevation at its waterline and
the current (docs/model-decisions.md), which changed them. The SSP files of both cases were
re-recorded when export-ssp began to choose the explicit pairing from the loop gains (both cases
now export the tendon-motion pairing: docs/coupling.md); the runs were left unchanged. The quick
reproduction's ``results.json`` was re-recorded when a run from an initial offset began to start
with the tendon's static lateral pull as the hinge force (its free vibrations' Newton stops
elsewhere inside its tolerance: up to 7e-5 of a near-zero mean). All were re-recorded when the hull
took the paper's reading of its added mass (on the full section: docs/model-decisions.md), Gauss
strips, the exact wet volume with faces across the surface, and the face columns in the time series;
the SSP files also for the new hull parameters (added_mass an Integer, stop_on_submergence,
strip_rule, max_pitch 1.4) and the flat SSV without false Booleans (fmpy's SSP runner sets them true).
The quick reproduction's ``results.json`` was re-recorded when every JSON file became strict JSON: its
four infinite zero-upcrossing periods (runs that never cross their mean) are null now; nothing else
changed. The SSP files were re-recorded when every choice of the FMUs became an Integer code (the sea's
spectrum, stretching and frequency_rule, so that fmpy's SSP runner can set a JONSWAP sea); the runs,
which set the same values through the codes, were unchanged. The spring's runs (case1-spring,
case2-spring) and the quick reproduction's ``results.json`` were re-recorded when ``auto`` began to give
the spring under a heavy hull the explicit tendon-motion exchange instead of ijcsa (docs/coupling.md,
"What auto picks"): the spring's numbers moved, no claim's verdict did.
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

RUNS = {
    "case1-beam": ["case1", "--tendon", "beam", "--duration", "60"],
    "case1-spring": ["case1", "--tendon", "spring", "--duration", "60"],
    "case2-beam": ["case2", "--tendon", "beam", "--hs", "2", "--duration", "60"],
    "case2-spring": ["case2", "--tendon", "spring", "--hs", "2", "--duration", "60"],
    "case1-current": ["case1-current", "--duration", "60"],
    "light-hull-jacobi": ["light-hull", "--coupling", "explicit-jacobi", "--dt", "0.005", "--output-interval", "0.05", "--duration", "20"],
    "case1-monolithic": ["case1", "--solver", "monolithic", "--duration", "20"],
}
SSP = {"case1": ["case1"], "case2": ["case2"]}
# what differs between two runs of the same thing: wall clocks and where they ran
VOLATILE = {"wall_time_s", "message"}


def cli(*args):
    return [sys.executable, "-m", "orchestrator",
            *args]


def produce(out: Path, fmu_dir: Path | None = None, only=None) -> None:
    """Write every baseline artefact into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    extra = ["--fmu-dir", str(fmu_dir)] if fmu_dir else []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for name, args in RUNS.items():
            if only and name not in only:
                continue
            mono = "monolithic" in args
            subprocess.run(cli("run", *args, "--quiet", "--out", str(tmp / name), *([] if mono else extra)),
                           check=True)
            shutil.copy(tmp / name / "timeseries.csv", out / f"{name}.csv")
        for name, args in SSP.items():
            if only and f"ssp-{name}" not in only:
                continue
            p = tmp / f"{name}.ssp"
            subprocess.run(cli("export-ssp", *args, "--out", str(p), *extra), check=True,
                           stdout=subprocess.DEVNULL)
            with zipfile.ZipFile(p) as z:
                (out / f"ssp-{name}.ssd").write_bytes(z.read("SystemStructure.ssd"))
                (out / f"ssp-{name}.ssv").write_bytes(z.read("resources/tlp.ssv"))
        if not only or "reproduce" in only:
            subprocess.run(cli("reproduce", "--quick", "--out", str(tmp / "rep"), *extra), check=True,
                           stdout=subprocess.DEVNULL)
            doc = json.loads((tmp / "rep" / "results.json").read_text())
            (out / "reproduce-quick.json").write_text(json.dumps(strip_volatile(doc), indent=1, sort_keys=True))


def strip_volatile(o):
    if isinstance(o, dict):
        return {k: strip_volatile(v) for k, v in o.items() if k not in VOLATILE}
    if isinstance(o, list):
        return [strip_volatile(v) for v in o]
    return o


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "baseline")
    ap.add_argument("--fmu-dir", type=Path)
    a = ap.parse_args()
    produce(a.out, a.fmu_dir)
