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
from orchestrator.analysis.response_statistics import peak_frequencies
from orchestrator.campaigns.reproduction.analysis import hull_to_tendon_inertia_load, pm_band, std_ratio

from orchestrator.campaigns.reproduction.paper import JUDGE, PAPER

__all__ = ["Evidence", "evaluate_claims", "CLAIMS", "fmt", "CASE2_SEA"]

# the sea state [m] the Case 2 hull lasts a whole run in (the study's case2-*-hs2 runs): at Hs 3 m and
# above its top floods within two minutes
CASE2_SEA = "2"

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

    def claim(self, no, text, paper, ours, holds, why):
        self.claims.append({"claim": no, "statement": text, "paper": paper, "ours": ours,
                            "holds": holds, "explanation": why})


def _pinned_pinned_hz(tension: float) -> float:
    """The tendon's first lateral frequency with its top held [Hz]: the most a top mass can give."""
    w, _ = BeamTendon(TendonProperties()).modes(tension, top_fixed=True)
    return float(w[0] / (2 * math.pi))


def natural_frequencies(ev: Evidence) -> None:
    """Claims 1a-1c: Case 1's natural frequencies, and where they sit against the PM range. Each
    frequency with the hull's added mass (the default) and without it (``CA_body = 0``)."""
    A, claim = ev.run, ev.claim
    rel = JUDGE["frequency_rel"]
    lo9, hi9 = ev.pm9
    m1, m0 = ev.modes[("case1", "beam")], ev.modes[("case1", "beam-without-added-mass")]
    f1s, f1p = m1.dominant("surge").frequency_hz, m1.dominant("pitch").frequency_hz
    f0s, f0p = m0.dominant("surge").frequency_hz, m0.dominant("pitch").frequency_hz
    fpp = _pinned_pinned_hz(m1.equilibrium_tension_N)
    free1 = A("case1-free")
    pk1 = free1["peaks"].get("hull_surge_m", []) if free1 else []
    claim("1a", "Case 1: first natural frequency in surge about 0.44 Hz", f"{PAPER['case1_surge_hz']} Hz",
          f"{f1s:.4f} Hz with the hull's added mass, {f0s:.4f} Hz without (modes); free-vibration PSD peak "
          f"{fmt(pk1[0] if pk1 else math.nan, 4)} Hz",
          any(abs(f - PAPER["case1_surge_hz"]) <= rel * PAPER["case1_surge_hz"] for f in (f1s, f0s)),
          f"Not reproducible from the printed parameters: no top mass gives a first frequency above the "
          f"tendon's own with its top held, {fpp:.3f} Hz (pinned-pinned, {m1.equilibrium_tension_N / 1e6:.1f} MN "
          f"top tension with the tendon's mass and added mass). Without the hull's added mass the 453 kg "
          f"hull is nearly a free top ({f0s:.3f} Hz, half the pinned-pinned value); with it, the column's "
          f"added mass makes the surge a pendulum ({f1s:.4f} Hz).")
    claim("1b", "Case 1: natural frequency in pitch about 0.83 Hz", f"{PAPER['case1_pitch_hz']} Hz",
          f"{f1p:.3f} Hz with the hull's added mass, {f0p:.3g} Hz without (modes, the mode with most of its "
          "energy in the hull's pitch)",
          any(abs(f - PAPER["case1_pitch_hz"]) <= rel * PAPER["case1_pitch_hz"] for f in (f1p, f0p)),
          "With the added mass the column's fluid inertia about the hinge sets the pitch mode against the "
          "hydrostatic pitch stiffness; without it the 453 kg hull pitches at the hinge-held 8.97 Hz, where "
          "the 50-node tendon's own modes mix with it. Neither reading gives 0.83 Hz; the paper does not "
          "say which mass and stiffness give it (docs/model-decisions.md).")
    claim("1c", "Case 1: both frequencies above the PM range (Hs 9 m)",
          "above the PM range", f"PM range {lo9:.3f}-{hi9:.3f} Hz "
          f"({100 * JUDGE['pm_band'][0]:g}-{100 * JUDGE['pm_band'][1]:g} % of the variance); "
          f"surge {f1s:.3f} Hz, pitch {f1p:.3g} Hz (without the added mass {f0s:.3f} and {f0p:.3g} Hz)",
          bool(f1s > hi9 and f1p > hi9),
          "The PM spectrum's upper tail is long: the band is defined by variance quantiles. With the added "
          "mass both modes fall inside or below the band; without it both are above it.")


def case_responses(ev: Evidence) -> None:
    """Claims 2a-2b: Case 2 against Case 1, and the frequency Case 2 responds at."""
    A, claim, t0 = ev.run, ev.claim, ev.t0
    lo9, hi9 = ev.pm9
    m2, m0 = ev.modes[("case2", "beam")], ev.modes[("case2", "beam-without-added-mass")]
    f2s, f2p = m2.dominant("surge").frequency_hz, m2.dominant("pitch").frequency_hz
    f0p = m0.dominant("pitch").frequency_hz
    a1, a2 = A("case1-all-hs9"), A("case2-all-hs9")
    if a1 and a2 and a1["data"] is not None and a2["data"] is not None:
        r12, t1 = std_ratio(a2, a1, "hull_surge_m", t0)
        if math.isfinite(r12):
            claim("2a", "Case 2: surge amplitudes larger than Case 1 (Hs 9 m, waves on hull and tendon)",
                  "larger", f"std(surge) Case 2 / Case 1 = {r12:.3g} over {t0:g}-{t1:g} s", bool(r12 > 1.0),
                  "Compared over the same window and sea (same seed); Case 2 at Hs 9 m stops when its hull "
                  "floods (claim 5).")
        else:
            claim("2a", "Case 2: surge amplitudes larger than Case 1 (Hs 9 m, waves on hull and tendon)",
                  "larger", f"n/a: the Case 2 hull floods at {a2['end_time_s']:g} s, before the analysis "
                  f"window starts at {t0:g} s", None,
                  "With its added mass the tilted Case 2 hull pitches at 0.10 Hz, inside the PM band of Hs 9 m, "
                  "and floods its top within the first minute (docs/model-decisions.md).")
    a2 = A(f"case2-all-hs{CASE2_SEA}") or a2
    fr2 = a2["stats"]["hull_surge_m"]["peak_frequency_hz"] if a2 and a2["stats"] else math.nan
    fp2 = a2["stats"]["hull_pitch_rad"]["peak_frequency_hz"] if a2 and a2["stats"] else math.nan
    ok2 = all(math.isfinite(f) and abs(f - PAPER["case2_response_hz"]) <= JUDGE["response_rel"] * PAPER["case2_response_hz"]
              for f in (fr2, fp2))
    claim("2b", "Case 2: surge and pitch respond at about 0.06 Hz, within the PM range",
          f"{PAPER['case2_response_hz']} Hz",
          f"response PSD peaks: surge {fmt(fr2, 3)} Hz, pitch {fmt(fp2, 3)} Hz (Hs {CASE2_SEA} m, window "
          f"{fmt(a2['window'] if a2 and 'window' in a2 else math.nan)} s); natural frequencies "
          f"{f2s:.4f} Hz (surge) and {f2p:.3f} Hz (pitch) with the hull's added mass, pitch {f0p:.3f} Hz "
          f"without; PM range {lo9:.3f}-{hi9:.3f} Hz", ok2,
          "The heavy hull follows the waves: its response peaks at the sea's peak, between its surge "
          f"mode (below the PM range) and its pitch mode. Judged at Hs {CASE2_SEA} m, whose run lasts: at "
          "Hs 9 m the hull floods within the first minute (claim 5), too short a window to resolve 0.06 Hz; "
          f"the PM peak of Hs {CASE2_SEA} m is {pm_peak_hz(float(CASE2_SEA)):.3f} Hz.")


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
              "(at Hs 9 m the hull floods). Minor peaks of a random-sea PSD come from the sea's realisation (hull "
              "surge shows them too); the tendon's own modes sit at "
              f"{fmt([m.frequency_hz for m in m2.modes if m.label.startswith('tendon')][:3], 3)} Hz.")


def tendon_wave_loads(ev: Evidence) -> None:
    """Claim 4: what wave loads on the tendon do to the hull's surge."""
    A, claim, t0 = ev.run, ev.claim, ev.t0
    base = ev.study.runs[0].scenario
    fpk = make_spectrum("pierson-moskowitz", 9.0, 0.0, 3.3, 9.81).peak_frequency / (2 * math.pi)
    h = base["hull"]
    # the model scales the column's Morison inertia by the volume factor, as its buoyancy
    scale = h["volume_factor"] if h["inertia_volume_scaling"] else 1.0
    load_ratio = scale * hull_to_tendon_inertia_load(h["outer_diameter"], base["tendon"]["outer_diameter"],
                                                     h["water_depth"] - base["tendon"]["length"],
                                                     h["water_depth"], fpk)
    load_text = (f"The column (D = {h['outer_diameter']:g} m, from the surface to the hinge, its inertia "
                 f"scaled by the volume factor {scale:g} as in the model) takes {load_ratio:.0f} times the "
                 f"tendon's (D = {base['tendon']['outer_diameter']:g} m, below it) Morison inertia load at "
                 f"the PM peak ({fpk:.3f} Hz, deep-water decay)")
    for case, want in (("case1", "increase"), ("case2", "none")):
        for hs in (("9",) if case == "case1" else ("9", CASE2_SEA)):
            h, a = A(f"{case}-hull-hs{hs}"), A(f"{case}-all-hs{hs}")
            if not (h and a and h["data"] is not None and a["data"] is not None):
                continue
            r, t1 = std_ratio(a, h, "hull_surge_m", t0)
            if not math.isfinite(r):
                claim("4", f"{'Case 1' if case == 'case1' else 'Case 2'}: wave forces on the tendon "
                      f"{'significantly increase' if want == 'increase' else 'do not increase'} the surge "
                      f"amplitude (Hs {hs} m)", "increase" if want == "increase" else "no change",
                      f"n/a: the hull floods at {min(a['end_time_s'], h['end_time_s']):g} s, before the analysis "
                      f"window starts at {t0:g} s", None, "The run stops where the model's range ends (claim 5).")
                continue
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


def static_equilibrium(ev: Evidence) -> None:
    """Claims 5a-5b: Case 2's tilted equilibrium, and the volume that makes it upright."""
    A, claim = ev.run, ev.claim
    e2 = ev.eq["case2"]
    free2 = A("case2-free")
    mean_p = free2["stats"]["hull_pitch_rad"]["mean"] if free2 and free2["stats"] else math.nan
    claim("5a", "Case 2: the hull pitches to a non-zero equilibrium", "non-zero",
          f"{e2['pitch_rad']:.4f} rad ({math.degrees(e2['pitch_rad']):.1f} deg) static; mean pitch of the "
          f"free vibration {fmt(mean_p, 4)} rad", bool(e2["pitch_rad"] > 0.01),
          "The upright hull's pitch stiffness is negative: its buoyancy (less the tendon's pull) acts "
          "below the centre of buoyancy needed for stability.")
    vf = e2["upright_volume_factor"]
    claim("5b", "Case 2: with more hull volume it stays upright", "upright with more volume",
          f"upright and stable from a volume factor of {fmt(vf, 4)} (the paper's "
          f"{ev.eq['case2']['volume_factor']:g})", bool(math.isfinite(vf)),
          "Found by root-finding the upright pitch stiffness in the volume factor (hull.volume_factor).")


def massless_spring(ev: Evidence) -> None:
    """Claims 6a-6b: what the massless spring misses."""
    A, claim, t0 = ev.run, ev.claim, ev.t0
    m1 = ev.modes[("case1", "beam")]
    f1s = m1.dominant("surge").frequency_hz
    m1s = ev.modes[("case1", "spring")]
    fs_spring = m1s.dominant("surge").frequency_hz
    f0s = ev.modes[("case1", "beam-without-added-mass")].dominant("surge").frequency_hz
    misses = bool(abs(fs_spring - f1s) > JUDGE["spring_freq_rel"] * f1s)
    claim("6a", "A massless-spring tendon misses the Case 1 natural frequency (effect 1)", "misses",
          f"Case 1 surge: spring {fs_spring:.4f} Hz, beam {f1s:.4f} Hz (with the hull's added mass); "
          f"beam {f0s:.4f} Hz without it",
          misses,
          "On a taut string of tension T and length L a top mass M swings at omega^2 = T / (L M). With the "
          "column's added mass (5.4e6 kg at the paper's volume factor) M dwarfs the tendon's 0.2e6 kg, and "
          "the spring's pendulum is the beam's: the paper's effect 1 holds only for a hull without added "
          "mass, whose light top the tendon's mass then dominates (docs/model-decisions.md)."
          if not misses else
          "Without the tendon's mass the hull on a taut string of tension T and length L has "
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



CLAIMS = (natural_frequencies, case_responses, tendon_peaks, tendon_wave_loads, static_equilibrium, massless_spring)


def evaluate_claims(an: dict, modes: dict, eq: dict, settings: dict, st) -> list[dict]:
    """Every claim of the paper, judged: a list of rows (see the module's docstring)."""
    ev = Evidence(an, modes, eq, settings, st)
    for judge in CLAIMS:
        judge(ev)
    return ev.claims
