"""`tlp-cosim reproduce --quick` end to end: every run made, every figure drawn, the claims table filled from
the runs, the modes against the free-vibration peaks, failures recorded and kept."""
import csv
import json
import re

import pytest

from orchestrator.cli import main
from orchestrator.campaigns.study import load_study

# one process runs the whole module: the quick reproduction is made once
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("reproduce")]


@pytest.fixture(scope="module")
def report(tmp_path_factory, built_fmus):
    out = tmp_path_factory.mktemp("reproduce")
    fmu_dir = built_fmus["waves"].parent
    assert main(["reproduce", "--quick", "--out", str(out), "--fmu-dir", str(fmu_dir)]) == 0
    return out


def test_report_exists_with_every_figure_it_names(report):
    md = (report / "report.md").read_text()
    html = (report / "report.html").read_text()
    figs = re.findall(r"\]\((figures/[^)]+\.png)\)", md)
    assert len(figs) >= 18 + 7 + 2          # a figure per run, overlays, mode shapes
    for f in figs:
        assert (report / f).stat().st_size > 10_000, f
        assert f in html


def test_claims_table_is_filled_from_the_runs(report):
    res = json.loads((report / "results.json").read_text())
    ids = [c["claim"] for c in res["claims"]]
    assert len(ids) == len(set(ids))                     # every row its own label
    assert {"1a", "1b", "1c", "2a", "2b", "3", "4a", "4b", "4c", "5a", "5b", "6a", "6b"} <= set(ids)
    for c in res["claims"]:
        # n/a only where the runs stopped before their analysis window
        assert c["holds"] in (True, False) or (c["holds"] is None and c["ours"].startswith("n/a")), c
        assert re.search(r"\d", c["ours"]), c        # a number of ours in every row
        assert c["explanation"]
    # the numbers in the table are those of the analysis in the same file, under every reading
    c1 = next(c for c in res["claims"] if c["claim"] == "1a")
    f1 = res["modes"]["case1-beam"]["dominant_surge_hz"]
    assert f"{f1:.4f}" in c1["ours"]
    for r in ("strip", "lumped", "scaled", "none"):
        assert f"{r} {res['modes'][f'case1-beam:{r}']['dominant_surge_hz']:.3g}" in c1["ours"]
    assert "0.367 Hz" in c1["explanation"]
    c2b = next(c for c in res["claims"] if c["claim"] == "2b")
    for r in ("strip", "lumped"):
        assert f"{r} {res['modes'][f'case2-beam:{r}']['dominant_pitch_hz']:.3g}" in c2b["ours"]
    # claim 3 on Case 2, as the paper states it; claim 4 with the model's own inertia force
    c3 = next(c for c in res["claims"] if c["claim"] == "3")
    assert "(Case 2)" in c3["statement"] and "Hs 2 m" in c3["ours"]
    c4 = next(c for c in res["claims"] if c["claim"] == "4a")
    # the column's inertia load on the full section: four times the 429 of the volume-scaled one
    assert "the full section" in c4["explanation"] and "1718 times" in c4["explanation"]
    c5 = next(c for c in res["claims"] if c["claim"] == "5a")
    assert f"{res['equilibrium']['case2']['pitch_rad']:.4f}" in c5["ours"]


def test_modes_agree_with_the_free_vibration_peaks_where_the_runs_resolve_them(report):
    res = json.loads((report / "results.json").read_text())
    checked = [r for r in res["modes_vs_psd"] if r["agrees"] is not None]
    # Case 1 beam surge, Case 2 beam surge and pitch, Case 2 spring surge and pitch
    assert len(checked) >= 5
    for r in checked:
        assert r["agrees"], r
    unresolved = [r for r in res["modes_vs_psd"] if r["agrees"] is None]
    assert all("not resolved" in r["note"] for r in unresolved)


def test_every_run_is_recorded_and_failures_keep_their_rows(report):
    st = load_study("paper", quick=True)
    index = json.loads((report / "runs" / "index.json").read_text())
    assert {r["key"] for r in index} == {r.key for r in st.runs}
    for r in index:
        rows = list(csv.DictReader(open(report / "runs" / r["key"] / "timeseries.csv")))
        assert float(rows[-1]["time_s"]) == pytest.approx(r["end_time"], abs=0.1)
        if r["status"] != "completed":
            assert "stopped at t =" in r["message"]
    stats = list(csv.DictReader(open(report / "statistics.csv")))
    assert {s["run"] for s in stats} == {r["key"] for r in index}
