"""The reproduction's figures: each run's time histories and PSDs, beam against spring, the tendon's
deflected shapes and the first mode shapes (drawn by ``orchestrator.campaigns.figures``)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from orchestrator.campaigns import figures
from orchestrator.analysis.response_statistics import welch_psd
from orchestrator.campaigns.reproduction.analysis import QUANT, read_timeseries

__all__ = ["draw_figures"]


def draw_figures(out: Path, st, an: dict, modes: dict, cases: list) -> dict:
    """Every figure into ``out/figures``; returns {"runs", "overlays", "shapes", "modes"}: {key: path}."""
    figdir = out / "figures"
    fig_paths = {}
    for key, a in an.items():
        if not a["psd"]:
            continue
        d = a["data"]
        case = a["case"]
        m = modes[(case, a["tendon"])]
        marks = {"hull_surge_m": [m.dominant("surge").frequency_hz],
                 "hull_pitch_rad": [m.dominant("pitch").frequency_hz],
                 "tendon_surge_282m_m": [x.frequency_hz for x in m.modes[:3]]}
        title = (f"{key}: {a['status']} at t = {a['end_time_s']:g} s"
                 + ("" if a["forcing"] == "none" else f", Hs {a['Hs_m']:g} m, PSD over {a['window'][0]:g}-{a['window'][1]:g} s"))
        fmax = 1.0 if case != "case2" else 0.4
        # the tension's PSD is the analysis's; the elevation's is taken here, over the same window
        psds = dict(a["psd"])
        p = psds[QUANT[0]]
        sel = (d["time_s"] >= a["window"][0]) & (d["time_s"] <= a["window"][1])
        if np.count_nonzero(sel) >= 16 and np.std(d["eta_m"][sel]) > 0:
            psds["eta_m"] = welch_psd(d["eta_m"][sel], a["dt"], p.segment_s)
        cols = QUANT + [c for c, *_ in figures.EXTRA_PANELS]
        fig_paths[key] = figures.plot_run(title, d["time_s"], {c: d[c] for c in cols}, psds,
                                          figdir / f"{key}.png", f_max=fmax, marks=marks)
    overlay_paths = {}
    for r in st.runs:
        if r.tendon != "beam":
            continue
        b, s = an.get(f"{r.id}-beam"), an.get(f"{r.id}-spring")
        if not (b and s and b["psd"] and s["psd"]):
            continue
        overlay_paths[r.id] = figures.plot_overlay(
            f"{r.id}: beam and massless-spring tendon on the same sea (seed {r.scenario['waves']['seed']})",
            {"beam": (b["data"]["time_s"], b["data"]["hull_surge_m"]),
             "spring": (s["data"]["time_s"], s["data"]["hull_surge_m"])},
            {"beam": b["psd"]["hull_surge_m"], "spring": s["psd"]["hull_surge_m"]},
            figdir / f"overlay_{r.id}.png", f_max=1.0 if r.scenario.name != "case2" else 0.4)
    shape_paths = {}
    for r in st.runs:
        path = out / "runs" / r.key / "tendon_shape.csv"
        if r.tendon != "beam" or not path.is_file():
            continue
        sd = read_timeseries(path)
        if sd is None:
            continue
        times = np.unique(sd["time_s"])
        a = an[r.key]
        picks = sorted({float(times[np.argmin(np.abs(times - f * times[-1]))]) for f in st.shape_fractions})
        if a["data"] is not None:
            tmax = float(a["data"]["time_s"][np.argmax(np.abs(a["data"]["hull_surge_m"]))])
            picks = sorted(set(picks) | {float(times[np.argmin(np.abs(times - tmax))])})
        shapes = {}
        for tp in picks:
            rows = sd[sd["time_s"] == tp]
            shapes[tp] = (np.concatenate([[0.0], rows["height_m"]]), np.concatenate([[0.0], rows["lateral_m"]]))
        shape_paths[r.key] = figures.plot_shapes(f"{r.key}: deflected tendon\n(largest hull surge at "
                                                 f"t = {tmax:g} s)" if a["data"] is not None else r.key,
                                                 shapes, figdir / f"shapes_{r.key}.png")
    mode_paths = {c: figures.plot_modes(f"{c}, beam tendon: first mode shapes", modes[(c, "beam")],
                                        figdir / f"modes_{c}.png") for c in cases}

    cur, base = an.get("case1-current-beam"), an.get("case1-all-hs9-beam")
    if cur and base and cur["psd"] and base["psd"]:
        overlay_paths["case1-current"] = figures.plot_overlay(
            "case1: the same sea without and with a uniform 1 m/s current (beam tendon)",
            {"no current": (base["data"]["time_s"], base["data"]["hull_surge_m"]),
             "1 m/s current": (cur["data"]["time_s"], cur["data"]["hull_surge_m"])},
            {"no current": base["psd"]["hull_surge_m"], "1 m/s current": cur["psd"]["hull_surge_m"]},
            figdir / "overlay_case1-current.png", f_max=1.0)
    return {"runs": fig_paths, "overlays": overlay_paths, "shapes": shape_paths, "modes": mode_paths}
