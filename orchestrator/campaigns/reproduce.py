"""``tlp-cosim reproduce``: run the paper's study, analyse it, draw its figures, and write a report that
sets our numbers beside the paper's claims (docs/reproduction.md lists them and how each is judged).

Every number in the report comes from the runs just made, the modal
analysis and the static equilibria; nothing is typed in but the paper's
own values (``PAPER`` below) and the thresholds by which a claim is judged
to hold (``JUDGE``), both printed in the report.
"""
from __future__ import annotations

import csv
import dataclasses
import html
import json
import math
import platform
import time
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from fmus.hull.equilibrium import pitch_stiffness, stable_equilibrium
from fmus.hull.properties import HullProperties
from fmus.waves.wave_field import make_spectrum
from orchestrator.campaigns import figures
from orchestrator.reference.modes import natural_modes
from orchestrator.analysis.response_statistics import peak_frequencies, response_statistics, welch_psd
from orchestrator.campaigns.study import load_study, run_study

__all__ = ["reproduce", "PAPER", "JUDGE", "analyse_run", "pm_band"]

# What the paper reports (docs/reproduction.md, "How a claim is judged")
PAPER = {"case1_surge_hz": 0.44, "case1_pitch_hz": 0.83, "case2_response_hz": 0.06,
         "tendon_282m_peaks_hz": [0.12, 0.17, 0.22]}
# How close counts as agreement
JUDGE = {"frequency_rel": 0.15,        # "about 0.44 Hz": within 15 %
         "response_rel": 0.25,         # "about 0.06 Hz" for a response peak of a random sea
         "peak_abs_hz": 0.02,          # a tendon PSD peak within 0.02 Hz of the paper's
         "significant_ratio": 1.10,    # tendon wave loads "significantly increase" surge: std ratio > 1.1
         "no_effect_ratio": 0.10,      # "do not": std ratio within 1 +- 0.1
         "spring_freq_rel": 0.20,      # the spring "misses" a frequency it gets wrong by more than 20 %
         "pm_band": (0.01, 0.99),      # the PM range: between these quantiles of the wave variance
         "resolved_steps": 20}         # a run resolves frequencies below 1 / (20 dt)

QUANT = [q[0] for q in figures.QUANTITIES]


# ---------------------------------------------------------------------------------------------- analysis
def _read(path: Path):
    if not path.is_file():
        return None
    d = np.genfromtxt(path, delimiter=",", names=True)
    return d if d.size >= 2 else None


def analyse_run(spec, record, settings) -> dict:
    """Statistics, PSDs and peaks of one run over its analysis window (random seas: after the
    transient; free vibrations: the whole record, one Hann segment)."""
    d = _read(Path(record.out_dir) / "timeseries.csv")
    out = {"key": spec.key, "id": spec.id, "tendon": spec.tendon, "forcing": spec.forcing,
           "case": spec.scenario.name, "Hs_m": float(spec.scenario["waves"]["Hs"]) if spec.forcing != "none" else 0.0,
           "status": record.status, "message": record.message, "end_time_s": record.end_time,
           "wall_time_s": record.wall_time, "data": d, "stats": {}, "psd": {}, "peaks": {}}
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


def _mode_vs_psd(analysis, an, kind, col) -> dict:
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
    peaks = an["peaks"][col]
    if not peaks:
        row["note"] = "no PSD peak"
        return row
    near = min(peaks, key=lambda f: abs(f - m.frequency_hz))
    row["psd_peak_hz"] = near
    row["agrees"] = bool(abs(near - m.frequency_hz) <= p.df)
    return row


# ---------------------------------------------------------------------------------------------- claims
def _fmt(x, d=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    if isinstance(x, (list, tuple)):
        return ", ".join(_fmt(v, d) for v in x)
    return f"{x:.{d}g}"


def evaluate_claims(an: dict, modes: dict, eq: dict, settings: dict, st) -> list[dict]:
    def A(run_id, tendon="beam"):
        return an.get(f"{run_id}-{tendon}")

    t0 = float(settings["transient"])
    claims = []

    def claim(no, text, paper, ours, holds, why):
        claims.append({"claim": no, "statement": text, "paper": paper, "ours": ours,
                       "holds": holds, "explanation": why})

    lo9, hi9 = pm_band(9.0)
    m1, m2 = modes[("case1", "beam")], modes[("case2", "beam")]
    f1s, f1p = m1.dominant("surge").frequency_hz, m1.dominant("pitch").frequency_hz
    f2s, f2p = m2.dominant("surge").frequency_hz, m2.dominant("pitch").frequency_hz
    free1 = A("case1-free")
    pk1 = free1["peaks"].get("hull_surge_m", []) if free1 else []
    rel = JUDGE["frequency_rel"]
    claim("1a", "Case 1: first natural frequency in surge about 0.44 Hz", f"{PAPER['case1_surge_hz']} Hz",
          f"{f1s:.4f} Hz (modes); free-vibration PSD peak {_fmt(pk1[0] if pk1 else math.nan, 4)} Hz",
          abs(f1s - PAPER["case1_surge_hz"]) <= rel * PAPER["case1_surge_hz"],
          f"Our surge mode is the tendon's first lateral mode carrying the light hull: a taut string of "
          f"{m1.equilibrium_tension_N / 1e6:.1f} MN top tension with the tendon's mass and added mass. "
          "The paper prints neither its node count nor its effective tension; a 0.44 Hz first mode would "
          f"need {(0.44 / f1s) ** 2:.1f} times our tension-to-mass ratio.")
    claim("1b", "Case 1: natural frequency in pitch about 0.83 Hz", f"{PAPER['case1_pitch_hz']} Hz",
          f"{f1p:.3f} Hz (modes)", abs(f1p - PAPER["case1_pitch_hz"]) <= rel * PAPER["case1_pitch_hz"],
          "Our Case 1 pitch mode is the light hull (453 kg, 171 kg m2 about its centre of mass) pitching "
          "about its hinge against its hydrostatic pitch stiffness, without lateral added mass "
          "(CA_body = 0, docs/model-decisions.md); the paper does not say which mass and stiffness "
          "give its 0.83 Hz.")
    claim("1c", "Case 1: both frequencies above the PM range (Hs 9 m)",
          "above the PM range", f"PM range {lo9:.3f}-{hi9:.3f} Hz "
          f"({100 * JUDGE['pm_band'][0]:g}-{100 * JUDGE['pm_band'][1]:g} % of the variance); "
          f"surge {f1s:.3f} Hz, pitch {f1p:.3g} Hz", bool(f1s > hi9 and f1p > hi9),
          "The PM spectrum's upper tail is long: the band is defined by variance quantiles.")
    a1, a2 = A("case1-all-hs9"), A("case2-all-hs9")
    if a1 and a2 and a1["data"] is not None and a2["data"] is not None:
        r12, t1 = std_ratio(a2, a1, "hull_surge_m", t0)
        claim("2a", "Case 2: surge amplitudes larger than Case 1 (Hs 9 m, waves on hull and tendon)",
              "larger", f"std(surge) Case 2 / Case 1 = {r12:.3g} over {t0:g}-{t1:g} s", bool(r12 > 1.0),
              "Compared over the same window and sea (same seed); Case 2 at Hs 9 m stops when its hull "
              "floods (claim 5).")
    fr2 = a2["stats"]["hull_surge_m"]["peak_frequency_hz"] if a2 and a2["stats"] else math.nan
    fp2 = a2["stats"]["hull_pitch_rad"]["peak_frequency_hz"] if a2 and a2["stats"] else math.nan
    ok2 = all(math.isfinite(f) and abs(f - PAPER["case2_response_hz"]) <= JUDGE["response_rel"] * PAPER["case2_response_hz"]
              for f in (fr2, fp2))
    claim("2b", "Case 2: surge and pitch respond at about 0.06 Hz, within the PM range",
          f"{PAPER['case2_response_hz']} Hz",
          f"response PSD peaks: surge {_fmt(fr2, 3)} Hz, pitch {_fmt(fp2, 3)} Hz (Hs 9 m, window "
          f"{_fmt(a2['window'] if a2 and 'window' in a2 else math.nan)} s); natural frequencies "
          f"{f2s:.4f} Hz (surge) and {f2p:.3f} Hz (pitch); PM range {lo9:.3f}-{hi9:.3f} Hz", ok2,
          "The heavy hull follows the waves: its response peaks at the sea's peak, between its surge "
          "mode (below the PM range) and its pitch mode (inside it). The PSD's resolution is set by "
          "the window the flooding leaves.")
    a9 = A("case1-all-hs9")
    if a9 and "tendon_surge_282m_m" in a9["psd"]:
        p = a9["psd"]["tendon_surge_282m_m"]
        ours = peak_frequencies(p, n=8, f_min=0.09, f_max=0.5)
        near = [min(ours, key=lambda f: abs(f - fp)) if ours else math.nan for fp in PAPER["tendon_282m_peaks_hz"]]
        ok = all(math.isfinite(n) and abs(n - fp) <= JUDGE["peak_abs_hz"] for n, fp in zip(near, PAPER["tendon_282m_peaks_hz"]))
        claim("3", "Tendon node at 282 m: less dominant peaks at 0.12, 0.17 and 0.22 Hz (Case 1, Hs 9 m)",
              "0.12, 0.17, 0.22 Hz", f"peaks in 0.09-0.5 Hz: {_fmt(sorted(ours), 3)} Hz (df {p.df:.3g} Hz); "
              f"nearest: {_fmt(near, 3)}", ok,
              "Minor peaks of a random-sea PSD depend on the realisation and the averaging; the tendon's "
              f"own modes sit at {_fmt([m.frequency_hz for m in m1.modes[:4]], 3)} Hz.")
    base = st.runs[0].scenario
    fpk = make_spectrum("pierson-moskowitz", 9.0, 0.0, 3.3, 9.81).peak_frequency / (2 * math.pi)
    load_ratio = hull_to_tendon_inertia_load(base["hull"]["outer_diameter"], base["tendon"]["outer_diameter"],
                                             base["hull"]["water_depth"] - base["tendon"]["length"],
                                             base["hull"]["water_depth"], fpk)
    load_text = (f"The column (D = {base['hull']['outer_diameter']:g} m, from the surface to the hinge) takes "
                 f"{load_ratio:.0f} times the tendon's (D = {base['tendon']['outer_diameter']:g} m, below it) "
                 f"Morison inertia load at the PM peak ({fpk:.3f} Hz, deep-water decay)")
    for case, want in (("case1", "increase"), ("case2", "none")):
        for hs in (("9",) if case == "case1" else ("9", "4.5")):
            h, a = A(f"{case}-hull-hs{hs}"), A(f"{case}-all-hs{hs}")
            if not (h and a and h["data"] is not None and a["data"] is not None):
                continue
            r, t1 = std_ratio(a, h, "hull_surge_m", t0)
            if want == "increase":
                holds = bool(r > JUDGE["significant_ratio"])
                text = "Case 1: wave forces on the tendon significantly increase the surge amplitude"
                why = (f"{load_text}: in our model the hull's own wave loads set the light hull's surge, "
                       f"and the tendon's add {100 * (r - 1):+.2g} % to its standard deviation. The paper's "
                       "stronger effect would need tendon loads comparable with the column's; it does not "
                       "print its hull forcing in enough detail to say why they were.") if not holds else \
                      (f"{load_text}; even so the tendon's loads, near its first mode, add "
                       f"{100 * (r - 1):.2g} % to the surge standard deviation.")
            else:
                holds = bool(abs(r - 1) <= JUDGE["no_effect_ratio"])
                text = f"Case 2: wave forces on the tendon do not increase the surge amplitude (Hs {hs} m)"
                why = (f"{load_text}; the heavy hull's inertia filters what is left. Ratio {r:.3g}."
                       + (" The Hs 9 m window is short (the hull floods), so its ratio scatters more."
                          if hs == "9" else ""))
            claim("4", text, "increase" if want == "increase" else "no change",
                  f"std(surge) hull and tendon loaded / hull only = {r:.3g} over {t0:g}-{t1:g} s", holds, why)
    e2 = eq["case2"]
    free2 = A("case2-free")
    mean_p = free2["stats"]["hull_pitch_rad"]["mean"] if free2 and free2["stats"] else math.nan
    claim("5a", "Case 2: the hull pitches to a non-zero equilibrium", "non-zero",
          f"{e2['pitch_rad']:.4f} rad ({math.degrees(e2['pitch_rad']):.1f} deg) static; mean pitch of the "
          f"free vibration {_fmt(mean_p, 4)} rad", bool(e2["pitch_rad"] > 0.01),
          "The upright hull's pitch stiffness is negative: its buoyancy (less the tendon's pull) acts "
          "below the centre of buoyancy needed for stability.")
    vf = e2["upright_volume_factor"]
    claim("5b", "Case 2: with more hull volume it stays upright", "upright with more volume",
          f"upright and stable from a volume factor of {_fmt(vf, 4)} (the paper's "
          f"{eq['case2']['volume_factor']:g})", bool(math.isfinite(vf)),
          "Found by root-finding the upright pitch stiffness in the volume factor (hull.volume_factor).")
    m1s = modes[("case1", "spring")]
    fs_spring = m1s.dominant("surge").frequency_hz
    claim("6a", "A massless-spring tendon misses the Case 1 natural frequency (effect 1)", "misses",
          f"Case 1 surge: spring {fs_spring:.3f} Hz, beam {f1s:.4f} Hz",
          bool(abs(fs_spring - f1s) > JUDGE["spring_freq_rel"] * f1s),
          "Without the tendon's mass the light hull on a taut string of tension T and length L has "
          "omega^2 = T / (L M): a far higher frequency.")
    hs_, as_ = A("case1-hull-hs9", "spring"), A("case1-all-hs9", "spring")
    hb, ab = A("case1-hull-hs9"), A("case1-all-hs9")
    if all(x and x["data"] is not None for x in (hs_, as_, hb, ab)):
        rs, _ = std_ratio(as_, hs_, "hull_surge_m", t0)
        rb, _ = std_ratio(ab, hb, "hull_surge_m", t0)
        effect = rb > JUDGE["significant_ratio"]
        claim("6b", "A massless-spring tendon misses the effect of tendon wave loads (effect 4)", "misses",
              f"std ratio (tendon loaded / not): spring {rs:.4g}, beam {rb:.4g}",
              bool(abs(rs - 1) < 0.02 and effect),
              "The spring carries no wave loads, so its two runs are the same run (ratio 1 by construction)."
              + ("" if effect else f" But our beam shows only {100 * (rb - 1):+.2g} % (claim 4): there is "
                                   "little for the spring to miss."))
    return claims


# ---------------------------------------------------------------------------------------------- report
class Doc:
    """Blocks rendered both to Markdown and to HTML."""

    def __init__(self):
        self.blocks = []

    def h(self, level, text):
        self.blocks.append(("h", level, text))

    def p(self, text):
        self.blocks.append(("p", text))

    def table(self, header, rows):
        self.blocks.append(("table", header, rows))

    def img(self, path, caption):
        self.blocks.append(("img", path, caption))

    def markdown(self) -> str:
        out = []
        for b in self.blocks:
            if b[0] == "h":
                out.append("#" * b[1] + " " + b[2])
            elif b[0] == "p":
                out.append(b[1])
            elif b[0] == "table":
                out.append("| " + " | ".join(b[1]) + " |")
                out.append("|" + "---|" * len(b[1]))
                out += ["| " + " | ".join(str(c).replace("|", "/") for c in r) + " |" for r in b[2]]
            elif b[0] == "img":
                out.append(f"![{b[2]}]({b[1]})\n\n*{b[2]}*")
            out.append("")
        return "\n".join(out)

    def html(self, title) -> str:
        e = html.escape
        out = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{e(title)}</title>",
               "<style>body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}"
               "table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #bbb;padding:3px 6px}"
               "img{max-width:100%}</style></head><body>"]
        for b in self.blocks:
            if b[0] == "h":
                out.append(f"<h{b[1]}>{e(b[2])}</h{b[1]}>")
            elif b[0] == "p":
                out.append(f"<p>{e(b[1])}</p>")
            elif b[0] == "table":
                out.append("<table><tr>" + "".join(f"<th>{e(c)}</th>" for c in b[1]) + "</tr>")
                out += ["<tr>" + "".join(f"<td>{e(str(c))}</td>" for c in r) + "</tr>" for r in b[2]]
                out.append("</table>")
            elif b[0] == "img":
                out.append(f"<figure><img src='{e(b[1])}' alt='{e(b[2])}'><figcaption>{e(b[2])}</figcaption></figure>")
        out.append("</body></html>")
        return "\n".join(out)


def _verdict(h):
    return "yes" if h is True else "no" if h is False else "n/a"


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o))


def reproduce(out: Path, quick: bool = False, jobs: int | None = None, study: str = "paper", log=print,
              fmu_dir: str | Path | None = None) -> Path:
    """Run the study, analyse it and write ``out/report.md``, ``report.html``, ``results.json``,
    ``statistics.csv`` and ``figures/``; returns the report's path."""
    t_start = time.perf_counter()
    out = Path(out)
    st = load_study(study, quick)
    settings = st.settings
    log(f"reproduce: {len(st.runs)} runs of study {st.name}{' (quick)' if quick else ''} into {out}")
    fmu_dirs = None
    if fmu_dir is not None:
        fmu_dirs = {(r.scenario["build"]["tendon_nodes"], r.scenario["build"]["hull_strips"]): Path(fmu_dir)
                    for r in st.runs}
    records = run_study(st, out, jobs, fmu_dirs=fmu_dirs, log=log)
    an = {}
    for spec, rec in zip(st.runs, records):
        a = analyse_run(spec, rec, settings)
        a["scenario_step"] = max(float(spec.scenario["run"]["macro_step"]),
                                 float(spec.scenario["hull"]["max_substep"]),
                                 float(spec.scenario["tendon"]["max_substep"]))
        an[spec.key] = a
    cases = sorted({r.scenario.name for r in st.runs})
    modes, eq = {}, {}
    for case in cases:
        base = next(r.scenario for r in st.runs if r.scenario.name == case)
        for model in ("beam", "spring"):
            modes[(case, model)] = natural_modes(base.with_overrides({"tendon": {"model": model}}), n_modes=200)
        hp = base.hull_properties()
        e = stable_equilibrium(hp, base["tendon"]["length"])
        eq[case] = {"pitch_rad": e.pitch, "tension_N": e.tension, "pitch_stiffness_Nm_rad": e.stiffness,
                    "upright_volume_factor": upright_volume_factor(hp, base["tendon"]["length"]),
                    "volume_factor": hp.volume_factor}
    claims = evaluate_claims(an, modes, eq, settings, st)

    # ---- figures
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
        fig_paths[key] = figures.plot_run(title, d["time_s"], {c: d[c] for c in QUANT}, a["psd"],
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
        sd = _read(path)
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

    # ---- tables
    mode_rows = []
    for case in cases:
        for model in ("beam", "spring"):
            free = an.get(f"{case}-free-{model}")
            for kind, col in (("surge", "hull_surge_m"), ("pitch", "hull_pitch_rad")):
                row = _mode_vs_psd(modes[(case, model)], free, kind, col)
                mode_rows.append({"case": case, "tendon": model, "quantity": kind, **row})
    stat_rows = []
    for key, a in an.items():
        for col in QUANT + ["top_tension_N"]:
            s = a["stats"].get(col)
            if s:
                stat_rows.append({"run": key, "status": a["status"], "end_time_s": a["end_time_s"],
                                  "window_start_s": a["window"][0], "window_end_s": a["window"][1],
                                  "quantity": col, **s,
                                  "psd_peaks_hz": " ".join(f"{f:.4g}" for f in a["peaks"][col][:4])})
    with open(out / "statistics.csv", "w", newline="") as f:
        if stat_rows:
            w = csv.DictWriter(f, fieldnames=list(stat_rows[0]))
            w.writeheader()
            w.writerows(stat_rows)

    # ---- document
    doc = Doc()
    doc.h(1, f"Reproduction of Adrezin & Benaroya (1999){' - quick run' if quick else ''}")
    n_ok = sum(1 for c in claims if c["holds"] is True)
    doc.p(f"{len(st.runs)} co-simulations of the study '{st.name}' ({st.description}); {n_ok} of "
          f"{len(claims)} claims hold by the thresholds below. Every number here was computed by "
          f"`tlp-cosim reproduce{' --quick' if quick else ''}` from the runs in `runs/`; "
          f"generated {time.strftime('%Y-%m-%d %H:%M:%S')} on {platform.node()} "
          f"(Python {platform.python_version()}), {time.perf_counter() - t_start:.0f} s wall.")
    doc.h(2, "The paper's claims")
    doc.table(["#", "claim", "paper", "ours", "holds", "why the numbers differ or agree"],
              [[c["claim"], c["statement"], c["paper"], c["ours"], _verdict(c["holds"]), c["explanation"]]
               for c in claims])
    doc.p("Thresholds: " + "; ".join(f"{k} = {v}" for k, v in JUDGE.items()) + ".")
    doc.h(2, "What the paper leaves out, and what we chose")
    doc.p(f"Free vibrations start from a hinge surge of {st.free_offset:g} m with the tendon in its static "
          f"shape and the hull at its pitch equilibrium, in still water, and last {settings['free_duration']:g} s; "
          f"random seas last {settings['waves_duration']:g} s (Pierson-Moskowitz, Borgman's method with "
          f"{st.runs[0].scenario['waves']['n_components']} components, seed {st.runs[0].scenario['waves']['seed']}, "
          f"wave ramp {st.runs[0].scenario['waves']['ramp_time']:g} s), of which the first "
          f"{settings['transient']:g} s are cut before statistics. Tendon of "
          f"{st.runs[0].scenario['build']['tendon_nodes']} segments, macro step "
          f"{st.runs[0].scenario['run']['macro_step']:g} s, FMU substep {st.runs[0].scenario['hull']['max_substep']:g} s, "
          "no structural damping (the only damping is the Morison drag and HHT-alpha = -0.05 in the hull). "
          f"PSDs: Welch, Hann window, 50 % overlap, segments of {settings['psd_segment']:g} s for random seas; "
          "a single Hann segment over the whole record for free vibrations. The paper's misprints and our "
          "readings of them: docs/model-decisions.md.")
    doc.h(2, "Static equilibrium")
    doc.table(["case", "pitch [rad]", "pitch [deg]", "top tension [N]", "pitch stiffness [N m/rad]",
               "volume factor for upright"],
              [[c, f"{e['pitch_rad']:.4f}", f"{math.degrees(e['pitch_rad']):.2f}", f"{e['tension_N']:.4g}",
                f"{e['pitch_stiffness_Nm_rad']:.4g}", _fmt(e["upright_volume_factor"], 4)] for c, e in eq.items()])
    doc.h(2, "Natural frequencies: linearised modes against free-vibration PSD peaks")
    doc.p("`tlp-cosim modes` linearises the coupled system about its static equilibrium; the dominant "
          "surge (pitch) mode is the one with the largest share of the static surge (pitch) response. "
          "It agrees when the nearest PSD peak of the free vibration is within the PSD's resolution df.")
    doc.table(["case", "tendon", "quantity", "mode [Hz]", "PSD peak [Hz]", "df [Hz]", "agrees", "note"],
              [[r["case"], r["tendon"], r["quantity"], f"{r['mode_hz']:.4g}", _fmt(r["psd_peak_hz"], 4),
                _fmt(r["df_hz"], 3), _verdict(r["agrees"]), r["note"]] for r in mode_rows])
    for c in cases:
        m = modes[(c, "beam")]
        doc.p(f"{c}, beam tendon, first modes: " + "; ".join(f"{x.frequency_hz:.4f} Hz ({x.label})" for x in m.modes[:6]))
        doc.img(f"figures/{mode_paths[c].name}", f"{c}: first tendon mode shapes")
    doc.h(2, "Runs and response statistics")
    rows = []
    for key, a in an.items():
        s = a["stats"]
        rows.append([key, a["status"], f"{a['end_time_s']:g}", f"{a['wall_time_s']:.0f}",
                     _fmt(s.get("hull_surge_m", {}).get("std", math.nan)),
                     _fmt(s.get("hull_surge_m", {}).get("max_abs_deviation", math.nan)),
                     _fmt(s.get("hull_surge_m", {}).get("significant_response", math.nan)),
                     _fmt(s.get("hull_pitch_rad", {}).get("mean", math.nan)),
                     _fmt(s.get("hull_pitch_rad", {}).get("std", math.nan)),
                     _fmt(s.get("tendon_surge_282m_m", {}).get("std", math.nan)),
                     _fmt(a["peaks"].get("hull_surge_m", [])[:3], 3)])
    doc.table(["run", "status", "end [s]", "wall [s]", "surge std [m]", "surge max dev [m]",
               "surge 4 std [m]", "pitch mean [rad]", "pitch std [rad]", "tendon 282 m std [m]",
               "surge PSD peaks [Hz]"], rows)
    failed = [a for a in an.values() if a["status"] != "completed"]
    for a in failed:
        doc.p(f"{a['key']} stopped at t = {a['end_time_s']:g} s: {' '.join(a['message'].split())[:400]}")
    doc.p("All statistics per run and quantity: statistics.csv; every run's time series: runs/<run>/timeseries.csv.")
    doc.h(2, "Figures")
    for key, pth in fig_paths.items():
        doc.img(f"figures/{pth.name}", f"{key}: time histories and PSDs (dashed: natural frequencies)")
    for rid, pth in overlay_paths.items():
        doc.img(f"figures/{pth.name}", f"{rid}: beam vs massless spring, hull surge")
    for key, pth in shape_paths.items():
        doc.img(f"figures/{pth.name}", f"{key}: tendon deflected shape")
    (out / "report.md").write_text(doc.markdown())
    (out / "report.html").write_text(doc.html("Reproduction of Adrezin & Benaroya (1999)"))
    results = {"study": st.name, "quick": quick, "settings": settings, "paper": PAPER, "judge": JUDGE,
               "claims": claims, "modes_vs_psd": mode_rows, "equilibrium": eq,
               "modes": {f"{c}-{m}": v.as_dict() for (c, m), v in modes.items()},
               "runs": [{k: v for k, v in a.items() if k not in ("data", "psd")} for a in an.values()],
               "wall_time_s": time.perf_counter() - t_start}
    (out / "results.json").write_text(json.dumps(results, indent=1, default=_json_default))
    log(f"reproduce: {n_ok}/{len(claims)} claims hold; report in {out / 'report.md'} "
        f"({time.perf_counter() - t_start:.0f} s)")
    return out / "report.md"
