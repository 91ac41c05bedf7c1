"""One realisation's summary row (``summary.csv``, ``summary.json``): its response statistics over the
analysed window, the sea as applied, its fatigue, and the samples of each extreme-value estimate.
"""
from __future__ import annotations

import math
import os
import socket
from pathlib import Path

import numpy as np

from orchestrator.analysis.extreme_samples import censored_at_failure, extreme_sample
from orchestrator.analysis.response_statistics import response_statistics
from orchestrator.app.limits import fatigue_life
from orchestrator.engine.outputs import probe_column

__all__ = ["RESPONSES", "APPLIED_SEA_COLUMNS", "SUMMARY_COLUMNS", "EXTREMES", "VALIDATED_METHODS"]

# the responses summarised per realisation: column, short name
# (None: the tendon's probe column, named after the scenario's probe height, orchestrator/engine/outputs.py)
RESPONSES = [("hull_surge_m", "surge_m"), ("hull_pitch_rad", "pitch_rad"), ("top_tension_N", "tension_N"),
             (None, "tendon_probe_m")]


APPLIED_SEA_COLUMNS = ("spectrum", "applied_Hs_m", "applied_Tp_s", "applied_gamma", "applied_peak_frequency_Hz")
"""The sea as applied (orchestrator/app/results.py, ``applied_sea``): JONSWAP's Tp = 0 and gamma = 0 resolved,
a table's own Hs."""


SUMMARY_COLUMNS = (["tag", "case", "tendon", "Hs_m", "Tp_s", "seed", *APPLIED_SEA_COLUMNS, "status", "message",
                    "end_time_s",
                    "wall_time_s", "worker", "window_s", "transient_s", "block_s", "probe_height_m",
                    "tension_fatigue_damage_per_year", "tension_fatigue_life_years", "failed_before_cut"]
                   + [f"{n}_{s}" for _, n in RESPONSES for s in ("mean", "std", "min", "max", "maxabs_dev")])


# the extremes estimated across realisations: name, column, sign (-1: a minimum), unit
EXTREMES = [("surge_max", "hull_surge_m", 1.0, "m"), ("tension_max", "top_tension_N", 1.0, "N"),
            ("tension_min", "top_tension_N", -1.0, "N")]


# the methods the validation against 3-hour runs supports for each extreme (docs/ensembles.md,
# benchmarks/bench_extremes_validation.py); a summary leads with the most conservative of them
VALIDATED_METHODS = {"surge_max": ("blocks", "pot"), "tension_max": ("blocks", "pot"), "tension_min": ("runs",)}


def _summarise(sc, tag: str, run_dir: Path, res, analysis: dict) -> dict:
    """One realisation's row: its statistics over the window from ``analysis["transient_s"]`` and, under
    ``extremes``, the data of each extreme-value estimate (``EXTREMES``) with blocks of
    ``analysis["block_s"]``; a failed run's last block and cycle are censored."""
    transient = float(analysis["transient_s"])
    w = sc["waves"]
    row = {"tag": tag, "case": sc.name, "tendon": sc["tendon"]["model"], "Hs_m": float(w["Hs"]),
           "Tp_s": float(w["Tp"]), "seed": int(w["seed"]), "status": res.status,
           "message": " ".join(res.message.split())[:500], "end_time_s": res.end_time,
           "wall_time_s": res.wall_time, "worker": f"{socket.gethostname()}:{os.getpid()}", "window_s": 0.0,
           "transient_s": transient, "block_s": float(analysis["block_s"]), "analysis": dict(analysis),
           "probe_height_m": float(sc["tendon"]["probe_height"]),
           "extremes": {}}
    from orchestrator.app.results import applied_sea_of
    sea = applied_sea_of(sc) or {}
    row.update({"spectrum": w["spectrum"], "applied_Hs_m": sea.get("Hs_m"), "applied_Tp_s": sea.get("Tp_s"),
                "applied_gamma": sea.get("gamma"), "applied_peak_frequency_Hz": sea.get("peak_frequency_Hz")})
    for _, n in RESPONSES:
        for s in ("mean", "std", "min", "max", "maxabs_dev"):
            row[f"{n}_{s}"] = math.nan
    row["tension_fatigue_damage_per_year"] = math.nan
    row["tension_fatigue_life_years"] = math.nan
    row["failed_before_cut"] = False
    path = run_dir / "timeseries.csv"
    if path.is_file():
        d = np.genfromtxt(path, delimiter=",", names=True)
        d = np.atleast_1d(d)
        if d.size >= 1:
            sel = d["time_s"] >= transient
            if d.size >= 8 and np.count_nonzero(sel) >= 8:
                dt = float(np.median(np.diff(d["time_s"])))
                row["window_s"] = float(d["time_s"][sel][-1] - d["time_s"][sel][0])
                for col, n in RESPONSES:
                    col = col or probe_column(sc["tendon"]["probe_height"])
                    st = response_statistics(d[col][sel], dt, segment_s=min(100.0, row["window_s"]))
                    row.update({f"{n}_mean": st.mean, f"{n}_std": st.std, f"{n}_min": st.minimum,
                                f"{n}_max": st.maximum, f"{n}_maxabs_dev": st.max_abs_deviation})
                for name, col, sign, _unit in EXTREMES:
                    row["extremes"][name] = extreme_sample(d[col][sel], dt, float(analysis["block_s"]),
                                                           failed=res.status == "failed", sign=sign)
                # the run's own fatigue count (orchestrator/app/limits.py), over the analysed window
                fat = fatigue_life(sc, d["time_s"], d["top_tension_N"], start=transient)
                if fat is not None:
                    row["tension_fatigue_damage_per_year"] = fat["damage_per_year"]
                    if fat["damage_per_year"] > 0:
                        row["tension_fatigue_life_years"] = fat["life_years"]
            elif res.status == "failed":
                # failed before the cut: each extreme over the window would have passed the value the run
                # had at its failure, so that value enters as a censored observation (never dropped)
                row["failed_before_cut"] = True
                for name, col, sign, _unit in EXTREMES:
                    row["extremes"][name] = censored_at_failure(float(np.atleast_1d(d[col])[-1]), float(analysis["block_s"]),
                                                                sign=sign)
    return row

