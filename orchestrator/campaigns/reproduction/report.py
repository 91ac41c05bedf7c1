"""The reproduction's report: its tables, ``statistics.csv``, and ``report.md`` / ``report.html`` from one
list of blocks (:class:`Doc`)."""
from __future__ import annotations

import html
import math
import platform
import time
from pathlib import Path

from fmus.hull.properties import ADDED_MASS_READINGS
from orchestrator.app.atomic import write_csv, write_text
from orchestrator.campaigns.reproduction.analysis import QUANT, mode_vs_psd
from orchestrator.campaigns.reproduction.claims import change_words, fmt
from orchestrator.campaigns.reproduction.paper import JUDGE

__all__ = ["Doc", "verdict", "mode_table", "statistics_rows", "write_statistics", "write_report"]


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
        """The Markdown rendered by Python-Markdown (code spans, emphasis, tables as the .md shows them)."""
        import markdown
        body = markdown.markdown(self.markdown(), extensions=["tables"], output_format="html")
        return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
                "<style>body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}"
                "table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #bbb;padding:3px 6px}"
                "code{background:#f3f3f3;padding:0 2px}img{max-width:100%}</style></head><body>\n"
                f"{body}\n</body></html>")


def verdict(h):
    return "yes" if h is True else "no" if h is False else "n/a"



def mode_table(cases: list, an: dict, modes: dict) -> list[dict]:
    """The dominant surge and pitch modes of each case and tendon against their free-vibration PSD peaks."""
    mode_rows = []
    for case in cases:
        for model in ("beam", "spring"):
            free = an.get(f"{case}-free-{model}")
            if free is None:
                continue          # a case of the study without free vibrations (case1-current)
            for kind, col in (("surge", "hull_surge_m"), ("pitch", "hull_pitch_rad")):
                row = mode_vs_psd(modes[(case, model)], free, kind, col)
                mode_rows.append({"case": case, "tendon": model, "quantity": kind, **row})
    return mode_rows


def statistics_rows(an: dict) -> list[dict]:
    """One row per run and quantity: the statistics over the analysis window and the PSD peaks."""
    stat_rows = []
    for key, a in an.items():
        for col in QUANT + ["top_tension_N"]:
            s = a["stats"].get(col)
            if s:
                stat_rows.append({"run": key, "status": a["status"], "end_time_s": a["end_time_s"],
                                  "window_start_s": a["window"][0], "window_end_s": a["window"][1],
                                  "quantity": col, **s,
                                  "psd_peaks_hz": " ".join(f"{f:.4g}" for f in a["peaks"][col][:4])})
    return stat_rows


def write_statistics(path: Path, stat_rows: list[dict]) -> None:
    write_csv(path, stat_rows)



def write_report(out: Path, st, quick: bool, claims: list, eq: dict, mode_rows: list, an: dict, modes: dict,
                 cases: list, paths: dict, t_start: float) -> int:
    """``out/report.md`` and ``out/report.html``; returns how many claims hold."""
    settings = st.settings
    doc = Doc()
    doc.h(1, f"Reproduction of Adrezin & Benaroya (1999){' - quick run' if quick else ''}")
    n_ok = sum(1 for c in claims if c["holds"] is True)
    n_no = sum(1 for c in claims if c["holds"] is False)
    n_na = len(claims) - n_ok - n_no
    if quick:
        doc.p("**A smoke test, not a reproduction.** The quick study's random seas last "
              f"{settings['waves_duration']:g} s with {settings['transient']:g} s cut: windows far too short "
              "for its statistics, spectra and so its verdicts to count. `tlp-cosim reproduce` (the full "
              "study) gives the verdicts.")
    doc.p(f"**{n_ok} hold, {n_no} do not, {n_na} n/a** of the paper's {len(claims)} claims, by the thresholds "
          f"below. {len(st.runs)} co-simulations of the study '{st.name}' ({st.description}). Every number here was computed by "
          f"`tlp-cosim reproduce{' --quick' if quick else ''}` from the runs in `runs/`; "
          f"generated {time.strftime('%Y-%m-%d %H:%M:%S')} on {platform.node()} "
          f"(Python {platform.python_version()}), {time.perf_counter() - t_start:.0f} s wall.")
    doc.h(2, "The paper's claims")
    doc.table(["#", "claim", "paper", "ours", "holds", "why the numbers differ or agree"],
              [[c["claim"], c["statement"], c["paper"], c["ours"], verdict(c["holds"]), c["explanation"]]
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
    doc.p("About the hinge, in still water; for a case with a current, under the current (its hinge offset "
          "in the last column).")
    doc.table(["case", "pitch [rad]", "pitch [deg]", "top tension [N]", "pitch stiffness [N m/rad]",
               "volume factor for upright", "under a current: hinge offset [m]"],
              [[c, f"{e['pitch_rad']:.4f}", f"{math.degrees(e['pitch_rad']):.2f}", f"{e['tension_N']:.4g}",
                f"{e['pitch_stiffness_Nm_rad']:.4g}" if not e.get("under_current") else "(still water's: "
                f"{e['pitch_stiffness_Nm_rad']:.4g})", fmt(e["upright_volume_factor"], 4),
                f"{e['offset_m']:.4g}" if e.get("under_current") else ""] for c, e in eq.items()])
    doc.h(2, "Natural frequencies: linearised modes against free-vibration PSD peaks")
    doc.p("`tlp-cosim modes` linearises the coupled system about its static equilibrium; the dominant "
          "surge (pitch) mode is the one with the largest share of the static surge (pitch) response. "
          "It agrees when the nearest PSD peak of the free vibration is within the PSD's resolution df.")
    doc.table(["case", "tendon", "quantity", "mode [Hz]", "PSD peak [Hz]", "df [Hz]", "agrees", "note"],
              [[r["case"], r["tendon"], r["quantity"], f"{r['mode_hz']:.4g}", fmt(r["psd_peak_hz"], 4),
                fmt(r["df_hz"], 3), verdict(r["agrees"]), r["note"]] for r in mode_rows])
    doc.p("Under each reading of the hull's added mass (`hull.added_mass`, docs/model-decisions.md), beam "
          "tendon, the dominant modes [Hz]; the runs use the scenario's reading.")
    rows = []
    paper_hz = {("case1", "surge"): "0.44", ("case1", "pitch"): "0.83", ("case2", "pitch"): "about 0.06 (response)"}
    for c in cases:
        if (c, "beam:strip") not in modes or c.endswith("current"):
            continue
        for kind in ("surge", "pitch"):
            rows.append([c, kind] + [f"{modes[(c, f'beam:{r}')].dominant(kind).frequency_hz:.4g}"
                                     for r in ADDED_MASS_READINGS] + [paper_hz.get((c, kind), "")])
    doc.table(["case", "mode"] + list(ADDED_MASS_READINGS) + ["paper"], rows)
    for c in cases:
        m = modes[(c, "beam")]
        doc.p(f"{c}, beam tendon, first modes: " + "; ".join(f"{x.frequency_hz:.4f} Hz ({x.label})" for x in m.modes[:6]))
        doc.img(f"figures/{paths['modes'][c].name}", f"{c}: first tendon mode shapes")
    doc.h(2, "Runs and response statistics")
    rows = []
    for key, a in an.items():
        s = a["stats"]
        rows.append([key, a["status"], f"{a['end_time_s']:g}", f"{a['wall_time_s']:.0f}",
                     fmt(s.get("hull_surge_m", {}).get("std", math.nan)),
                     fmt(s.get("hull_surge_m", {}).get("max_abs_deviation", math.nan)),
                     fmt(s.get("hull_surge_m", {}).get("significant_response", math.nan)),
                     fmt(s.get("hull_pitch_rad", {}).get("mean", math.nan)),
                     fmt(s.get("hull_pitch_rad", {}).get("std", math.nan)),
                     fmt(s.get("tendon_surge_282m_m", {}).get("std", math.nan)),
                     fmt(a["peaks"].get("hull_surge_m", [])[:3], 3)])
    doc.table(["run", "status", "end [s]", "wall [s]", "surge std [m]", "surge max dev [m]",
               "surge 4 std [m]", "pitch mean [rad]", "pitch std [rad]", "tendon 282 m std [m]",
               "surge PSD peaks [Hz]"], rows)
    failed = [a for a in an.values() if a["status"] != "completed"]
    for a in failed:
        doc.p(f"{a['key']} stopped at t = {a['end_time_s']:g} s: {' '.join(a['message'].split())[:400]}")
    doc.h(3, "The hull's faces across the surface")
    doc.p("The hull's top under water, or its bottom out of it (the cut cylinder's exact wet volume carries "
          "the run on: docs/model-decisions.md); at the macro step's resolution, from each run's run.json.")
    face_rows = []
    for key, a in an.items():
        for event, words in (("top_wet", "top under water"), ("bottom_dry", "bottom out of the water")):
            r = (a.get("face_crossings") or {}).get(event) or {}
            if r.get("count"):
                face_rows.append([key, words, r["count"], f"{r['total_s']:.4g}", f"{r['first_s']:g}",
                                  f"{a['end_time_s']:g}", a["status"]])
    if face_rows:
        doc.table(["run", "face", "times", "in all [s]", "first at [s]", "run end [s]", "status"], face_rows)
    else:
        doc.p("No run's hull crossed the surface with a face.")
    doc.p("All statistics per run and quantity: statistics.csv; every run's time series: runs/<run>/timeseries.csv.")
    cur = an.get("case1-current-beam")
    if cur and cur["stats"] and ("case1-current", "beam") in modes:
        m = modes[("case1-current", "beam")]
        base = an.get("case1-all-hs9-beam")
        doc.h(2, "Beyond the paper: a steady current")
        doc.p(f"case1-current is Case 1 in the same sea with a uniform 1 m/s current along the waves. Its mean "
              f"hull surge over the analysis window is {fmt(cur['stats']['hull_surge_m']['mean'], 4)} m "
              f"(without the current {fmt(base['stats']['hull_surge_m']['mean'] if base and base['stats'] else math.nan, 3)} m); "
              f"the static equilibrium under the current alone puts the hinge {m.equilibrium_offset_m:.4g} m "
              f"downstream, pitched {m.equilibrium_pitch_rad:.4g} rad: the waves' drag, quadratic in the total "
              "velocity, adds to the current's mean load. With the current the surge std "
              + change_words(cur["stats"]["hull_surge_m"]["std"],
                             base["stats"]["hull_surge_m"]["std"] if base and base["stats"] else math.nan)
              + f" ({fmt(cur['stats']['hull_surge_m']['std'], 3)} m against "
              f"{fmt(base['stats']['hull_surge_m']['std'] if base and base['stats'] else math.nan, 3)} m).")
    doc.h(2, "Figures")
    for key, pth in paths['runs'].items():
        doc.img(f"figures/{pth.name}", f"{key}: time histories and PSDs (dashed: natural frequencies)")
    for rid, pth in paths['overlays'].items():
        doc.img(f"figures/{pth.name}", f"{rid}: without and with the current, hull surge" if rid.endswith("current")
                else f"{rid}: beam vs massless spring, hull surge")
    for key, pth in paths['shapes'].items():
        doc.img(f"figures/{pth.name}", f"{key}: tendon deflected shape")
    write_text(out / "report.md", doc.markdown())
    write_text(out / "report.html", doc.html("Reproduction of Adrezin & Benaroya (1999)"))
    return n_ok, n_no, n_na
