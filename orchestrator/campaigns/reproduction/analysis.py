"""What the reproduction measures in each run and in the model: statistics, PSDs and peaks over the
analysis window, ratios between runs, the PM band, and the closed forms its claims cite."""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from fmus.hull.equilibrium import pitch_stiffness
from fmus.hull.properties import HullProperties
from fmus.waves.wave_field import make_spectrum
from orchestrator.analysis.response_statistics import peak_frequencies, response_statistics, welch_psd
from orchestrator.campaigns.figures import QUANTITIES
from orchestrator.campaigns.reproduction.paper import JUDGE

__all__ = ["QUANT", "read_timeseries", "analyse_run", "std_ratio", "pm_band", "hull_to_tendon_inertia_load",
           "upright_volume_factor", "mode_vs_psd"]

QUANT = [q[0] for q in QUANTITIES]


def read_timeseries(path: Path):
    if not path.is_file():
        return None
    d = np.genfromtxt(path, delimiter=",", names=True)
    return d if d.size >= 2 else None


def analyse_run(spec, record, settings) -> dict:
    """Statistics, PSDs and peaks of one run over its analysis window (random seas: after the
    transient; free vibrations: the whole record, one Hann segment)."""
    d = read_timeseries(Path(record.out_dir) / "timeseries.csv")
    out = {"key": spec.key, "id": spec.id, "tendon": spec.tendon, "forcing": spec.forcing,
           "case": spec.scenario.name, "Hs_m": float(spec.scenario["waves"]["Hs"]) if spec.forcing != "none" else 0.0,
           "status": record.status, "message": record.message, "end_time_s": record.end_time,
           "wall_time_s": record.wall_time, "data": d, "stats": {}, "psd": {}, "peaks": {}}
    try:
        out["face_crossings"] = json.loads((Path(record.out_dir) / "run.json").read_text()).get("face_crossings")
    except (OSError, ValueError):
        out["face_crossings"] = None
    if d is None:
        return out
    t = d["time_s"]
    free = spec.forcing == "none"
    t0 = 0.0 if free else float(settings["transient"])
    sel = t >= t0
    if np.count_nonzero(sel) < 16:
        out["window"] = (t0, float(t[-1]))
        return out
    dt = float(np.median(np.diff(t)))
    span = float(t[sel][-1] - t[sel][0])
    seg = span if free else min(float(settings["psd_segment"]), span)
    out["window"] = (float(t[sel][0]), float(t[sel][-1]))
    out["dt"] = dt
    for col in QUANT + ["top_tension_N"]:
        x = d[col][sel]
        out["stats"][col] = response_statistics(x, dt, seg).as_dict()
        p = welch_psd(x, dt, seg)
        out["psd"][col] = p
        out["peaks"][col] = peak_frequencies(p, n=6, f_min=2.5 * p.df if free else 0.0)
        # the peak column and the peaks list say the same: both above the free run's decaying mean
        out["stats"][col]["peak_frequency_hz"] = out["peaks"][col][0] if out["peaks"][col] else math.nan
    return out


def _std_between(an, col, t0, t1) -> float:
    d = an["data"]
    if d is None:
        return math.nan
    sel = (d["time_s"] >= t0) & (d["time_s"] <= t1)
    return float(np.std(d[col][sel])) if np.count_nonzero(sel) > 2 else math.nan


def std_ratio(a, b, col, t0) -> tuple[float, float]:
    """std of ``col`` in run a over std in run b, both over [t0, the earlier of their ends]; and that end."""
    t1 = min(a["end_time_s"], b["end_time_s"])
    return _std_between(a, col, t0, t1) / _std_between(b, col, t0, t1), t1


def pm_band(Hs: float, g: float = 9.81, q=JUDGE["pm_band"]) -> tuple[float, float]:
    """Frequencies [Hz] between which the PM spectrum of ``Hs`` holds the given quantiles of its variance."""
    s = make_spectrum("pierson-moskowitz", Hs, 0.0, 3.3, g)
    m0 = s.m0()
    lo, hi = s.partition([q[0] * m0, q[1] * m0])
    return float(lo / (2 * math.pi)), float(hi / (2 * math.pi))


def hull_to_tendon_inertia_load(hull_d: float, tendon_d: float, submerged: float, depth: float, f_hz: float,
                                 g: float = 9.81) -> float:
    """Ratio of the Morison inertia loads (deep-water kinematics decaying as exp(k z)) on the column,
    from the free surface down ``submerged`` [m], and on the tendon below it to the sea floor at ``depth``
    [m], at frequency ``f_hz``: (D_H / D_T)^2 (1 - e^{-k s}) / (e^{-k s} - e^{-k d})."""
    k = (2 * math.pi * f_hz) ** 2 / g
    return (hull_d / tendon_d) ** 2 * (1 - math.exp(-k * submerged)) / (math.exp(-k * submerged) - math.exp(-k * depth))


def upright_volume_factor(hp: HullProperties, hinge_height: float) -> float:
    """The smallest hull volume factor for which the upright hull is a stable equilibrium (nan if none
    up to the allowed 10)."""
    def k(vf):
        return pitch_stiffness(dataclasses.replace(hp, volume_factor=vf), hinge_height)
    if k(hp.volume_factor) > 0:
        return hp.volume_factor
    if k(10.0) <= 0:
        return math.nan
    return float(brentq(k, hp.volume_factor, 10.0, xtol=1e-6))


def mode_vs_psd(analysis, an, kind, col) -> dict:
    """The dominant mode of ``kind`` against the free-vibration PSD peaks of ``col``."""
    m = analysis.dominant(kind)
    row = {"mode_hz": m.frequency_hz, "label": m.label, "psd_peak_hz": math.nan, "df_hz": math.nan,
           "agrees": None, "note": ""}
    if an is None or col not in an["psd"]:
        row["note"] = "free-vibration run missing"
        return row
    p = an["psd"][col]
    row["df_hz"] = p.df
    limit = 1.0 / (JUDGE["resolved_steps"] * an["scenario_step"])
    nyq = 0.5 / an["dt"]
    if m.frequency_hz > min(limit, nyq):
        row["note"] = (f"not resolved by the run (above 1/({JUDGE['resolved_steps']} dt) = {limit:.2g} Hz"
                       + (f", output Nyquist {nyq:.2g} Hz)" if m.frequency_hz > nyq else ")"))
        return row
    # the peak search starts at 2.5 df (analyse_run): a mode below it has too few periods in the record
    if m.frequency_hz < 2.5 * p.df:
        row["note"] = (f"not resolved by the run (below 2.5 df = {2.5 * p.df:.2g} Hz: "
                       f"{m.frequency_hz / p.df:.2g} periods in the record)")
        return row
    peaks = an["peaks"][col]
    if not peaks:
        row["note"] = "no PSD peak"
        return row
    near = min(peaks, key=lambda f: abs(f - m.frequency_hz))
    row["psd_peak_hz"] = near
    row["agrees"] = bool(abs(near - m.frequency_hz) <= p.df)
    return row


