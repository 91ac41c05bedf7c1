"""The formulas the reproduction report computes its explanations with, against independent quadrature and
root checks."""
import dataclasses
import math

import pytest
from scipy.integrate import quad

from fmus.hull.equilibrium import pitch_stiffness
from fmus.hull.properties import HullProperties
from fmus.waves.wave_field import make_spectrum
from orchestrator.campaigns.reproduction import hull_to_tendon_inertia_load, pm_band, upright_volume_factor


def test_hull_to_tendon_load_ratio_is_the_ratio_of_depth_integrals():
    f, g = 0.067, 9.81
    k = (2 * math.pi * f) ** 2 / g
    hull = quad(lambda z: 30.0**2 * math.exp(-k * z), 0.0, 30.0)[0]
    tendon = quad(lambda z: 0.6096**2 * math.exp(-k * z), 30.0, 500.0)[0]
    assert hull_to_tendon_inertia_load(30.0, 0.6096, 30.0, 500.0, f, g) == pytest.approx(hull / tendon, rel=1e-10)


def test_pm_band_holds_the_requested_share_of_the_variance():
    s = make_spectrum("pierson-moskowitz", 9.0, 0.0, 3.3, 9.81)
    lo, hi = pm_band(9.0, q=(0.01, 0.99))
    m0 = quad(lambda w: s.density(w), 1e-3, 50.0, limit=200)[0]
    inside = quad(lambda w: s.density(w), 2 * math.pi * lo, 2 * math.pi * hi, limit=200)[0]
    assert inside / m0 == pytest.approx(0.98, abs=1e-6)
    assert lo < s.peak_frequency / (2 * math.pi) < hi


def test_upright_volume_factor_is_where_the_upright_pitch_stiffness_changes_sign():
    case2 = HullProperties(mass=4.53e6, inertia_cm=1.71e6)
    vf = upright_volume_factor(case2, 470.0)
    assert vf > case2.volume_factor          # upright is unstable at the paper's 0.25
    assert pitch_stiffness(dataclasses.replace(case2, volume_factor=vf * 0.999), 470.0) < 0
    assert pitch_stiffness(dataclasses.replace(case2, volume_factor=vf * 1.001), 470.0) > 0
    # a hull already stable upright keeps its own factor
    case1 = HullProperties(mass=453.0, inertia_cm=171.0)
    assert upright_volume_factor(case1, 470.0) == case1.volume_factor


def test_claim_sentences_follow_their_numbers(monkeypatch):
    """The sentences of claim 1c are computed from the same numbers as its row: move the PM band's upper
    edge below every mode and the sentence says both are above it under every reading; move it above
    every mode and it says under none. The helpers say where a frequency lies and how a std moved."""
    from types import SimpleNamespace

    from orchestrator.app.scenario import load_scenario
    from orchestrator.campaigns.reproduction import claims
    from orchestrator.reference.modes import natural_modes

    sc = load_scenario("case1")
    modes = {("case1", "beam"): natural_modes(sc, 50)}
    for r in claims.READINGS:
        modes[("case1", f"beam:{r}")] = natural_modes(sc.with_overrides({"hull": {"added_mass": r}}), 50)
    study = SimpleNamespace(runs=[SimpleNamespace(scenario=sc)])

    def sentence(band):
        monkeypatch.setattr(claims.Evidence, "pm9", property(lambda self: band))
        ev = claims.Evidence({}, modes, {}, {"transient": 60.0}, study)
        claims.natural_frequencies(ev)
        return next(c for c in ev.claims if c["claim"] == "1c")

    low = sentence((1e-4, 1e-3))
    assert "Both are above the band only under strip, lumped, scaled, none" in low["explanation"]
    assert low["holds"] is True
    high = sentence((1e-4, 100.0))
    assert "Under no reading are both above the band" in high["explanation"] and high["holds"] is False
    assert "strip: surge inside, pitch inside" in high["explanation"]
    assert claims.band_words(0.183, 0.048, 0.223) == "inside"
    assert claims.change_words(4.44, 3.78) == "rose by 17 %" and claims.change_words(3.0, 4.0) == "fell by 25 %"
