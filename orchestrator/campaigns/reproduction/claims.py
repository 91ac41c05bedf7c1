"""The paper's claims, each judged on the runs, the modes and the static equilibria (docs/reproduction.md).

A claim is a row: its number, the statement, the paper's value, ours,
whether it holds by the thresholds of ``paper.toml`` and why the numbers
differ or agree. ``CLAIMS`` lists the functions that judge them, one per
group of the paper's claims, in the report's order: to add a claim, add a
function here and its thresholds to ``paper.toml``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from fmus.tendon.beam import BeamTendon
from fmus.tendon.properties import TendonProperties
from fmus.waves.wave_field import make_spectrum
from fmus.hull.properties import ADDED_MASS_READINGS
from orchestrator.analysis.response_statistics import peak_frequencies
from orchestrator.campaigns.reproduction.analysis import hull_to_tendon_inertia_load, pm_band, std_ratio

from orchestrator.campaigns.reproduction.paper import JUDGE, PAPER

__all__ = ["Evidence", "evaluate_claims", "CLAIMS", "fmt", "CASE2_SEA", "band_words", "change_words",
           "by_reading", "response_band"]

# the sea state [m] whose Case 2 runs last in every seed tried (the study's case2-*-hs2 runs): at the
# paper's Hs 9 m the tendon of seed 1 goes slack at 35 s (docs/model-decisions.md)
CASE2_SEA = "2"
READINGS = ADDED_MASS_READINGS


def band_words(f: float, lo: float, hi: float) -> str:
    """Where frequency ``f`` lies against the band [lo, hi]: "below", "inside" or "above" it."""
    if not math.isfinite(f):
        return "n/a"
    return "below" if f < lo else "above" if f > hi else "inside"


def change_words(new: float, old: float) -> str:
    """"rose" or "fell" (or "stayed") from ``old`` to ``new``, with the relative change."""
    if not (math.isfinite(new) and math.isfinite(old)) or old == 0:
        return "n/a"
    r = new / old - 1
    return "stayed" if abs(r) < 5e-3 else f"{'rose' if r > 0 else 'fell'} by {100 * abs(r):.0f} %"


def by_reading(ev, case: str, kind: str, target: float | None = None, rel: float = 0.0):
    """The hull's dominant ``kind`` mode of ``case`` [Hz] under each reading of the added mass, as text
    ("strip 0.0649, lumped 0.0584, ..."), the frequencies by reading, and the readings within ``rel`` of
    ``target`` (the paper's value)."""
    f = {r: ev.modes[(case, f"beam:{r}")].dominant(kind).frequency_hz for r in READINGS}
    text = ", ".join(f"{r} {f[r]:.3g}" for r in READINGS) + " Hz"
    match = [r for r in READINGS if target is not None and abs(f[r] - target) <= rel * target]
    return text, f, match


def _matches(match) -> str:
    return ("the paper's value is matched under " + ", ".join(match)) if match else \
        "no reading of the added mass gives the paper's value"


def response_band(m) -> tuple[float, float]:
    """The band [Hz] that holds the hull's pitch mode of modal analysis ``m``: from the geometric mean of
    the pendulum surge and the pitch to that of the pitch and the next mode above it. A response
    frequency is the PSD's peak inside it, not the record's highest peak (the slow drift)."""
    fp = m.dominant("pitch").frequency_hz
    fs = m.dominant("surge").frequency_hz
    above = [x.frequency_hz for x in (m.all_modes or m.modes) if x.frequency_hz > fp * (1 + 1e-9)]
    lo = math.sqrt(fs * fp) if fs < fp else 0.5 * fp
    hi = math.sqrt(fp * above[0]) if above else 2.0 * fp
    return lo, hi

def pm_peak_hz(Hs: float) -> float:
    """The PM spectrum's peak frequency [Hz] for significant wave height ``Hs`` [m]."""
    return make_spectrum("pierson-moskowitz", Hs, 0.0, 3.3, 9.81).peak_frequency / (2 * math.pi)


def fmt(x, d=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    if isinstance(x, (list, tuple)):
        return ", ".join(fmt(v, d) for v in x)
    return f"{x:.{d}g}"



@dataclass
class Evidence:
    """What a claim is judged on: the analysed runs by key, the modes by (case, tendon), the static
    equilibria by case, the study's settings and the study; and the claims so far."""

    an: dict
    modes: dict
    eq: dict
    settings: dict
    study: object
    claims: list = field(default_factory=list)

    def run(self, run_id, tendon="beam"):
        return self.an.get(f"{run_id}-{tendon}")

    @property
    def t0(self) -> float:
        return float(self.settings["transient"])

    @property
    def pm9(self):
        return pm_band(9.0)

    def reading(self, case: str) -> str:
        """The added-mass reading of ``case``'s runs, as it is written in the scenario."""
        sc = next(r.scenario for r in self.study.runs if r.scenario.name == case)
        return f"added_mass = {sc['hull']['added_mass']}"

    def claim(self, no, text, paper, ours, holds, why):
        self.claims.append({"claim": no, "statement": text, "paper": paper, "ours": ours,
                            "holds": holds, "explanation": why})


def _pinned_pinned_hz(tension: float) -> float:
    """The tendon's first lateral frequency with its top held [Hz]: the most a top mass can give."""
    w, _ = BeamTendon(TendonProperties()).modes(tension, top_fixed=True)
    return float(w[0] / (2 * math.pi))


def natural_frequencies(ev: Evidence) -> None:
    """Claims 1a-1c: Case 1's natural frequencies, and where they sit against the PM range, under each
    reading of the hull's added mass (docs/model-decisions.md); the verdict is the scenario's own."""
    A, claim = ev.run, ev.claim
    rel = JUDGE["frequency_rel"]
    lo9, hi9 = ev.pm9
    m1 = ev.modes[("case1", "beam")]
    f1s, f1p = m1.dominant("surge").frequency_hz, m1.dominant("pitch").frequency_hz
    ts, fs, ms = by_reading(ev, "case1", "surge", PAPER["case1_surge_hz"], rel)
    tp, fp, mp = by_reading(ev, "case1", "pitch", PAPER["case1_pitch_hz"], rel)
    fpp = _pinned_pinned_hz(m1.equilibrium_tension_N)
    reading = ev.reading("case1")
    free1 = A("case1-free")
    pk1 = free1["peaks"].get("hull_surge_m", []) if free1 else []
    claim("1a", "Case 1: first natural frequency in surge about 0.44 Hz", f"{PAPER['case1_surge_hz']} Hz",
          f"{f1s:.4f} Hz ({reading}, modes); by reading: {ts}; free-vibration PSD peak "
          f"{fmt(pk1[0] if pk1 else math.nan, 4)} Hz",
          abs(f1s - PAPER["case1_surge_hz"]) <= rel * PAPER["case1_surge_hz"],
          f"{_matches(ms)}. No top mass gives a first frequency above the tendon's own with its top held, "
          f"{fpp:.3f} Hz (pinned-pinned, {m1.equilibrium_tension_N / 1e6:.1f} MN top tension with the "
          f"tendon's mass and added mass), so the paper's value cannot come from its printed parameters. "
          f"Without the hull's added mass the 453 kg hull is nearly a free top ({fs['none']:.3f} Hz, "
          f"{fs['none'] / fpp:.2g} of the pinned-pinned value); with it the surge is a pendulum "
          f"({fs['strip']:.4f} Hz on the full section).")
    claim("1b", "Case 1: natural frequency in pitch about 0.83 Hz", f"{PAPER['case1_pitch_hz']} Hz",
          f"{f1p:.3g} Hz ({reading}, the mode with most of its energy in the hull's pitch); by reading: {tp}",
          abs(f1p - PAPER["case1_pitch_hz"]) <= rel * PAPER["case1_pitch_hz"],
          f"{_matches(mp)}. With added mass the column's fluid inertia about the hinge sets the pitch mode "
          "against the hydrostatic pitch stiffness; without it the 453 kg hull's pitch mixes with the "
          "tendon's modes. The paper does not say which mass and stiffness give 0.83 Hz.")
    where = {r: (band_words(fs[r], lo9, hi9), band_words(fp[r], lo9, hi9)) for r in READINGS}
    words = "; ".join(f"{r}: surge {where[r][0]}, pitch {where[r][1]}" for r in READINGS)
    above = [r for r in READINGS if where[r] == ("above", "above")]
    claim("1c", "Case 1: both frequencies above the PM range (Hs 9 m)",
          "above the PM range", f"PM range {lo9:.3f}-{hi9:.3f} Hz "
          f"({100 * JUDGE['pm_band'][0]:g}-{100 * JUDGE['pm_band'][1]:g} % of the variance); "
          f"{reading}: surge {f1s:.3g} Hz, pitch {f1p:.3g} Hz",
          bool(f1s > hi9 and f1p > hi9),
          f"By reading, {words}. " + (f"Both are above the band only under {', '.join(above)}."
                                      if above else "Under no reading are both above the band.")
          + " The PM spectrum's upper tail is long: the band is defined by variance quantiles.")


def _lasting(ev, run_ids):
    """The first of the runs ``run_ids`` (beam) whose record reaches past the transient cut, with the
    words that say which was taken and why the others were not."""
    notes = []
    for rid in run_ids:
        a = ev.run(rid)
        if a and a["data"] is not None and a["end_time_s"] > ev.t0 + 10.0:
            return a, notes
        if a:
            notes.append(f"{rid} stopped at {a['end_time_s']:g} s ({_reason(a)})")
    return None, notes


def _reason(a) -> str:
    m = a.get("message", "")
    for key, words in (("tendon slack", "tendon slack"), ("max_pitch", "pitch beyond max_pitch"),
                       ("hull top under water", "hull top under water")):
        if key in m:
            return words
    return "failed" if a["status"] != "completed" else "completed"


def case_responses(ev: Evidence) -> None:
    """Claims 2a-2b: Case 2 against Case 1 at Hs 9 m, and the frequency Case 2 responds at."""
    A, claim, t0 = ev.run, ev.claim, ev.t0
    lo9, hi9 = ev.pm9
    m2 = ev.modes[("case2", "beam")]
    tp, fp, mp = by_reading(ev, "case2", "pitch", PAPER["case2_response_hz"], JUDGE["response_rel"])
    a2, notes = _lasting(ev, ["case2-all-hs9", "case2-all-hs9-seed2"])
    if a2 is not None:
        a1 = A("case1-all-hs9-seed2" if a2["id"].endswith("seed2") else "case1-all-hs9")
        r12, t1 = std_ratio(a2, a1, "hull_surge_m", t0) if a1 and a1["data"] is not None else (math.nan, t0)
        seed = "seed 2" if a2["id"].endswith("seed2") else "seed 1"
        claim("2a", "Case 2: surge amplitudes larger than Case 1 (Hs 9 m, waves on hull and tendon)",
              "larger", f"std(surge) Case 2 / Case 1 = {fmt(r12)} over {t0:g}-{t1:g} s ({seed})",
              bool(r12 > 1.0) if math.isfinite(r12) else None,
              "Compared over the same window and sea (the same seed). " + ("; ".join(notes) + ". " if notes else "")
              + f"The Case 2 hull's top was under water {_wet_words(a2)}.")
    else:
        claim("2a", "Case 2: surge amplitudes larger than Case 1 (Hs 9 m, waves on hull and tendon)",
              "larger", "n/a: " + "; ".join(notes), None,
              "No Case 2 run at Hs 9 m lasted past the analysis window's start (docs/model-decisions.md).")
    a2s = A(f"case2-all-hs{CASE2_SEA}")
    lo, hi = response_band(m2)
    def in_band(a, col):
        if not a or col not in a["psd"]:
            return math.nan
        p = a["psd"][col]
        sel = (p.f >= lo) & (p.f <= hi)
        return float(p.f[sel][p.S[sel].argmax()]) if sel.any() else math.nan
    fr2, fp2 = in_band(a2s, "hull_surge_m"), in_band(a2s, "hull_pitch_rad")
    top2 = a2s["stats"]["hull_surge_m"]["peak_frequency_hz"] if a2s and a2s["stats"] else math.nan
    target = PAPER["case2_response_hz"]
    ok2 = all(math.isfinite(f) and abs(f - target) <= JUDGE["response_rel"] * target for f in (fr2, fp2))
    fpk = pm_peak_hz(float(CASE2_SEA))
    claim("2b", "Case 2: surge and pitch respond at about 0.06 Hz, within the PM range",
          f"{target} Hz",
          f"response PSD peaks in the pitch mode's band {lo:.3g}-{hi:.3g} Hz: surge {fmt(fr2, 3)} Hz, pitch "
          f"{fmt(fp2, 3)} Hz (Hs {CASE2_SEA} m; the surge's highest peak, the slow drift, at {fmt(top2, 3)} Hz); "
          f"pitch mode by reading: {tp}; PM range {lo9:.3f}-{hi9:.3f} Hz", ok2,
          f"The pitch mode ({m2.dominant('pitch').frequency_hz:.3g} Hz, {ev.reading('case2')}) lies "
          f"{band_words(m2.dominant('pitch').frequency_hz, lo9, hi9)} the PM range of Hs 9 m; "
          f"{_matches(mp)}. The response peaks lie {_relation(fr2, fpk)} the sea's peak ({fpk:.3g} Hz at "
          f"Hs {CASE2_SEA} m). Judged at Hs {CASE2_SEA} m, whose runs last the whole record in every seed "
          "tried (docs/reproduction.md: the band).")


def _relation(f: float, ref: float) -> str:
    if not math.isfinite(f):
        return "(n/a) against"
    r = f / ref - 1
    return "at" if abs(r) <= 0.1 else f"{100 * abs(r):.0f} % {'above' if r > 0 else 'below'}"


def _wet_words(a) -> str:
    fc = (a.get("face_crossings") or {}).get("top_wet") or {}
    if not fc.get("count"):
        return "never"
    return f"{fc['count']} times, {fc['total_s']:.3g} s in all, first at {fc['first_s']:g} s"


def tendon_peaks(ev: Evidence) -> None:
    """Claim 3: the minor peaks of the tendon's surge at 282 m, which the paper states for Case 2."""
    A, claim = ev.run, ev.claim
    m2 = ev.modes[("case2", "beam")]
    a = A(f"case2-all-hs{CASE2_SEA}")
    if a and "tendon_surge_282m_m" in a["psd"]:
        p = a["psd"]["tendon_surge_282m_m"]
        ours = peak_frequencies(p, n=8, f_min=0.09, f_max=0.5)
        near = [min(ours, key=lambda f: abs(f - fp)) if ours else math.nan for fp in PAPER["tendon_282m_peaks_hz"]]
        ok = all(math.isfinite(n) and abs(n - fp) <= JUDGE["peak_abs_hz"] for n, fp in zip(near, PAPER["tendon_282m_peaks_hz"]))
        span = a["window"][1] - a["window"][0] if "window" in a else math.nan
        claim("3", "Tendon node at 282 m: less dominant peaks at 0.12, 0.17 and 0.22 Hz (Case 2)",
              "0.12, 0.17, 0.22 Hz", f"peaks in 0.09-0.5 Hz: {fmt(sorted(ours), 3)} Hz (df {p.df:.3g} Hz, "
              f"{fmt(span, 3)} s analysed, Hs {CASE2_SEA} m); nearest: {fmt(near, 3)}", ok,
              "Peaks 0.05 Hz apart need a resolution of 0.01 Hz or finer: Welch segments of 100 s or more, "
              f"and a record several times longer for averaging, which only the Hs {CASE2_SEA} m run gives "
              "(at Hs 9 m the tendon of seed 1 goes slack at 35 s). Minor peaks of a random-sea PSD come from the sea's realisation (hull "
              "surge shows them too); the tendon's own modes sit at "
              f"{fmt([m.frequency_hz for m in m2.modes if m.label.startswith('tendon')][:3], 3)} Hz.")


def tendon_wave_loads(ev: Evidence) -> None:
    """Claims 4a-4c: what wave loads on the tendon do to the hull's surge: Case 1 at Hs 9 m, Case 2 at
    Hs 9 m (seed 1, or seed 2 where seed 1 stops before the window) and at Hs 2 m."""
    A, claim, t0 = ev.run, ev.claim, ev.t0
    base = ev.study.runs[0].scenario
    fpk = make_spectrum("pierson-moskowitz", 9.0, 0.0, 3.3, 9.81).peak_frequency / (2 * math.pi)
    hp = base.hull_properties()
    scale = hp.inertia_scale
    load_ratio = scale * hull_to_tendon_inertia_load(hp.outer_diameter, base["tendon"]["outer_diameter"],
                                                     hp.water_depth - base["tendon"]["length"],
                                                     hp.water_depth, fpk)
    load_text = (f"The column (D = {hp.outer_diameter:g} m, from the surface to the hinge, its inertia on "
                 + ("the full section" if scale == 1.0 else f"{scale:g} of the section") +
                 f") takes {load_ratio:.0f} times the tendon's (D = {base['tendon']['outer_diameter']:g} m, "
                 f"below it) Morison inertia load at the PM peak ({fpk:.3f} Hz, deep-water decay)")
    cases = (("4a", "case1", "increase", "9", ("",)), ("4b", "case2", "none", "9", ("", "-seed2")),
             ("4c", "case2", "none", CASE2_SEA, ("",)))
    for no, case, want, hs, suffixes in cases:
        name = "Case 1" if case == "case1" else "Case 2"
        text = (f"{name}: wave forces on the tendon "
                f"{'significantly increase' if want == 'increase' else 'do not increase'} the surge amplitude "
                f"(Hs {hs} m)")
        paper = "increase" if want == "increase" else "no change"
        pair, notes = None, []
        for suf in suffixes:
            h, a = A(f"{case}-hull-hs{hs}{suf}"), A(f"{case}-all-hs{hs}{suf}")
            if not (h and a):
                continue
            end = min(h["end_time_s"], a["end_time_s"])
            if h["data"] is not None and a["data"] is not None and end > t0 + 10.0:
                pair = (h, a, "seed 2" if suf else "seed 1")
                break
            notes.append(f"seed {2 if suf else 1}: " + "; ".join(
                f"{x['id']} stopped at {x['end_time_s']:g} s ({_reason(x)})" for x in (h, a)
                if x["status"] != "completed"))
        if pair is None:
            if notes:
                claim(no, text, paper, "n/a: " + "; ".join(notes), None,
                      "No pair of runs lasted past the analysis window's start (docs/model-decisions.md).")
            continue
        h, a, seed = pair
        r, t1 = std_ratio(a, h, "hull_surge_m", t0)
        pct = 100 * (r - 1)
        if want == "increase":
            holds = bool(r > JUDGE["significant_ratio"])
            why = (f"{load_text}: the tendon's loads {'add' if pct >= 0 else 'take'} {abs(pct):.2g} % "
                   f"{'to' if pct >= 0 else 'from'} the surge standard deviation"
                   + (", above" if holds else ", below") + f" the {100 * (JUDGE['significant_ratio'] - 1):.0f} % "
                   "that counts as significant.")
        else:
            holds = bool(abs(r - 1) <= JUDGE["no_effect_ratio"])
            why = (f"{load_text}; the tendon's loads change the heavy hull's surge std by {pct:+.2g} %, "
                   + ("within" if holds else "beyond") + f" +-{100 * JUDGE['no_effect_ratio']:.0f} %.")
        if notes:
            why += " " + "; ".join(notes) + "."
        claim(no, text, paper, f"std(surge) hull and tendon loaded / hull only = {r:.3g} over {t0:g}-{t1:g} s "
              f"({seed})", holds, why)


def static_equilibrium(ev: Evidence) -> None:
    """Claims 5a-5b: Case 2's tilted equilibrium, and the volume that makes it upright."""
    A, claim = ev.run, ev.claim
    e2 = ev.eq["case2"]
    free2 = A("case2-free")
    mean_p = free2["stats"]["hull_pitch_rad"]["mean"] if free2 and free2["stats"] else math.nan
    claim("5a", "Case 2: the hull pitches to a non-zero equilibrium", "non-zero",
          f"{e2['pitch_rad']:.4f} rad ({math.degrees(e2['pitch_rad']):.1f} deg) static; mean pitch of the "
          f"free vibration {fmt(mean_p, 4)} rad", bool(e2["pitch_rad"] > 0.01),
          f"The upright hull's pitch stiffness is {e2['upright_stiffness_Nm_rad']:.3g} N m/rad: the buoyancy's "
          "restoring moment (the centre of buoyancy and the metacentric term of eq. 26) is smaller than the "
          "overturning moment of the hull's weight about the hinge, so the hull tilts until the submerged "
          "volume and its arm grow enough. The paper explains it by the tendon's buoyancy pushing the hull; "
          "that is not physical: the tendon pulls at the hinge and has no moment about it. Its pull (the "
          "tendon's net buoyancy) only sets the hinge height, and so the submerged length.")
    vf = e2["upright_volume_factor"]
    claim("5b", "Case 2: with more hull volume it stays upright", "upright with more volume",
          f"upright and stable from a volume factor of {fmt(vf, 4)} (the paper's "
          f"{ev.eq['case2']['volume_factor']:g})", bool(math.isfinite(vf)),
          "Found by root-finding the upright pitch stiffness in the volume factor (hull.volume_factor).")


def massless_spring(ev: Evidence) -> None:
    """Claims 6a-6b: what the massless spring misses."""
    A, claim, t0 = ev.run, ev.claim, ev.t0
    rel = JUDGE["spring_freq_rel"]
    f = {r: (ev.modes[("case1", f"spring:{r}")].dominant("surge").frequency_hz,
             ev.modes[("case1", f"beam:{r}")].dominant("surge").frequency_hz) for r in READINGS}
    fs_spring = ev.modes[("case1", "spring")].dominant("surge").frequency_hz
    f1s = ev.modes[("case1", "beam")].dominant("surge").frequency_hz
    misses = bool(abs(fs_spring - f1s) > rel * f1s)
    missed = [r for r in READINGS if abs(f[r][0] - f[r][1]) > rel * f[r][1]]
    claim("6a", "A massless-spring tendon misses the Case 1 natural frequency (effect 1)", "misses",
          f"Case 1 surge, spring against beam ({ev.reading('case1')}): {fs_spring:.4g} against {f1s:.4g} Hz; "
          "by reading: " + ", ".join(f"{r} {f[r][0]:.3g} / {f[r][1]:.3g}" for r in READINGS) + " Hz",
          misses,
          "On a taut string of tension T and length L a top mass M swings at omega^2 = T / (L M): the spring "
          f"misses the beam's frequency by more than {100 * rel:.0f} % under "
          + (", ".join(missed) if missed else "no reading")
          + ". With the column's added mass M dwarfs the tendon's 0.2e6 kg and the spring's pendulum is the "
          "beam's; without it the light top swings on the tendon's own mass, which the spring lacks "
          "(docs/model-decisions.md).")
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



CLAIMS = (natural_frequencies, case_responses, tendon_peaks, tendon_wave_loads, static_equilibrium, massless_spring)


def evaluate_claims(an: dict, modes: dict, eq: dict, settings: dict, st) -> list[dict]:
    """Every claim of the paper, judged: a list of rows (see the module's docstring)."""
    ev = Evidence(an, modes, eq, settings, st)
    for judge in CLAIMS:
        judge(ev)
    return ev.claims
