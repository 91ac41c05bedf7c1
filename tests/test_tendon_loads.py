"""Loads along the tendon and fatigue (orchestrator/analysis/tendon_loads.py, fatigue.py): against
closed forms, and the run's dataset against its own columns."""
import math

import numpy as np
import pandas as pd
import pytest

from orchestrator.analysis.fatigue import DNV_D_SEAWATER_CP, SNCurve, miner_damage, rainflow_ranges
from orchestrator.analysis.tendon_loads import (bending_moment, effective_tension, envelopes, fibre_damage,
                                                fibre_stress)
from orchestrator.app.api import slack_warnings


def test_the_bending_moment_of_a_parabola_is_constant_and_zero_at_the_pins():
    """v = a s (l - s): v_ss = -2a, so M = -2 a EI at every interior node, exactly (second differences
    are exact on a quadratic); the top (node N) is a pin."""
    n, length, a, EI = 50, 470.0, 1e-5, 3.2e8
    s = np.arange(1, n + 1) * length / n
    v = a * s * (length - s)
    M = bending_moment(v[None, :], length / n, EI)[0]
    np.testing.assert_allclose(M[:-1], -2 * a * EI, rtol=1e-9)
    assert M[-1] == 0.0


def test_effective_tension_grows_by_the_net_buoyancy_of_the_length_above():
    Te = effective_tension(np.array([5e7, 6e7]), np.array([0.0, 235.0, 470.0]), 470.0, 1200.0)
    np.testing.assert_allclose(Te, [[5e7 + 1200 * 470, 5e7 + 1200 * 235, 5e7], [6e7 + 1200 * 470, 6e7 + 1200 * 235, 6e7]])
    env = envelopes(Te)
    np.testing.assert_allclose(env["max"] - env["min"], 1e7) and np.testing.assert_allclose(env["std"], 5e6)
    # each extreme fibre: axial plus or minus M r / I
    assert fibre_stress(1e6, -2e3, 0.01, 1e-4, 0.3, side=-1.0)[()] == pytest.approx(1e8 + 2e3 * 0.3 / 1e-4)
    assert fibre_stress(1e6, -2e3, 0.01, 1e-4, 0.3, side=1.0)[()] == pytest.approx(1e8 - 2e3 * 0.3 / 1e-4)


@pytest.mark.parametrize("range_mpa", [40.0, 150.0])
def test_miner_damage_of_a_constant_amplitude_history_is_its_cycles_over_the_curve(range_mpa):
    """1000 cycles of a sine of range S about a mean: rainflow counts 1000 cycles of range S (to one
    half cycle at the ends), and the damage is 1000 / N(S), on either slope of the two-slope curve;
    the equivalent range is S."""
    t = np.linspace(0, 1000, 1000 * 40 + 1)
    stress = 3e8 + 0.5 * range_mpa * 1e6 * np.sin(2 * np.pi * t)
    r, n = rainflow_ranges(stress)
    assert n.sum() == pytest.approx(1000, abs=1) and np.allclose(r[n == 1], range_mpa * 1e6, rtol=1e-3)
    d = miner_damage(stress, 1000.0)
    N = DNV_D_SEAWATER_CP.cycles_to_failure(range_mpa)
    assert d["damage"] == pytest.approx(1000 / N, rel=2e-3)
    assert d["equivalent_range_mpa"] == pytest.approx(range_mpa, rel=1e-3)
    assert d["damage_per_year"] == pytest.approx(d["damage"] * 365.25 * 86400 / 1000)


def test_the_sn_curve_is_continuous_at_its_knee_and_a_user_curve_is_data():
    c = DNV_D_SEAWATER_CP
    knee = 10 ** ((c.log_a1 - math.log10(c.n_knee)) / c.m1)
    # continuous to the rounding of the published constants (three decimals of log a): 0.15 %
    assert c.cycles_to_failure(knee * (1 - 1e-9)) == pytest.approx(c.cycles_to_failure(knee * (1 + 1e-9)), rel=2e-3)
    own = SNCurve(log_a1=12.0, m1=3.0, log_a2=12.0, m2=3.0, n_knee=1e30, name="single slope")
    assert own.cycles_to_failure(100.0) == pytest.approx(1e12 / 100.0 ** 3)


def test_a_tension_near_slack_is_warned_about():
    t = np.arange(0, 10, 0.5)
    ts = pd.DataFrame({"top_tension_N": 5e7 - 4.8e6 * t}, index=pd.Index(t, name="time_s"))
    w = slack_warnings(ts)
    assert len(w) == 1 and "near slack" in w[0] and "t = 9.5 s" in w[0]
    assert slack_warnings(ts.iloc[:5]) == []


# the paper's section: A, I and the outer radius
_A, _I, _R = 0.0194, 8.7e-4, 0.3048


@pytest.mark.parametrize("range_mpa", [40.0, 300.0])      # S and S/2 on the m = 5, and on the m = 3 slope
def test_pure_alternating_bending_counts_full_cycles_at_each_fibre(range_mpa):
    """A bending moment alternating between -M0 and +M0 1000 times, no axial load: each extreme fibre
    sees 1000 cycles of range 2 M0 r / I, and Miner's sum is 1000 / N(S) on either slope within 1e-9 at
    both fibres. An absolute value of M (the previous rule) would count 2000 cycles of half the range:
    4 times less damage for m = 3, 16 times less for m = 5."""
    M0 = 0.5 * range_mpa * 1e6 * _I / _R
    M = M0 * np.cos(0.5 * np.pi * np.arange(4001))        # +M0, 0, -M0, 0, ...: +M0 first and last
    d = fibre_damage(np.zeros_like(M), M, _A, _I, _R, 1000.0)
    want = 1000.0 / DNV_D_SEAWATER_CP.cycles_to_failure(range_mpa)
    for f in d["per_fibre"]:
        assert f["damage"] == pytest.approx(want, rel=1e-9)
        assert f["cycles"] == pytest.approx(1000.0, rel=1e-12)
    folded = miner_damage(np.abs(M) * _R / _I, 1000.0)["damage"]
    m = 3.0 if range_mpa > 2 * 84 else 5.0
    assert want / folded == pytest.approx(2.0 ** m / 2.0, rel=1e-6)


def test_axial_and_bending_in_phase_damage_the_fibre_they_stretch_together():
    """Tension T0 + T1 cos and moment M0 cos in phase, 500 cycles: the +y fibre's range is
    2 (T1 / A + M0 r / I), the -y fibre's 2 |T1 / A - M0 r / I| (a hand count of each history's
    turning points), and the worst fibre reported is +y."""
    T0, T1 = 3e7, 2e5
    M0 = 4e4
    k = np.arange(1001)
    c = np.cos(np.pi * k)
    d = fibre_damage(T0 + T1 * c, M0 * c, _A, _I, _R, 500.0)
    plus = 2 * (T1 / _A + M0 * _R / _I) / 1e6
    minus = 2 * abs(T1 / _A - M0 * _R / _I) / 1e6
    N = DNV_D_SEAWATER_CP.cycles_to_failure
    assert d["per_fibre"][0]["damage"] == pytest.approx(500 / N(plus), rel=1e-9)
    assert d["per_fibre"][1]["damage"] == pytest.approx(500 / N(minus), rel=1e-9)
    assert d["worst_side"] == 1.0 and d["damage"] == d["per_fibre"][0]["damage"]


def test_the_papers_section_is_warned_about_and_a_section_that_holds_is_not():
    """The paper's tendon carries 53 MN on 0.0194 m2 of steel, a mean axial stress of 2.75 GPa, 7.7 times
    S355's yield: a warning before the run and in run.json (docs/tendon.md). A section of 1.2 m by
    1.0 m carries 154 MPa: no warning. The stress is the static top tension over the steel area."""
    import math

    from orchestrator.app.limits import mean_axial_stress, physical_limit_warnings, static_top_tension
    from orchestrator.app.scenario import load_scenario
    for preset in ("case1", "case2"):
        sc = load_scenario(preset)
        (w,) = physical_limit_warnings(sc)
        assert "times tendon.yield_stress = 355 MPa: a real steel section would yield" in w
        assert mean_axial_stress(sc) == pytest.approx(static_top_tension(sc) / sc.beam_properties().steel_area)
    sc = load_scenario("case1")
    hull = sc.hull_properties()
    assert static_top_tension(sc) == pytest.approx(hull.water_density * hull.g * hull.volume_factor * math.pi * 15.0 ** 2
                                                   * 30.0 - hull.mass * hull.g, rel=1e-3)
    thick = sc.with_overrides({"tendon": {"outer_diameter": 1.2, "inner_diameter": 1.0}})
    assert mean_axial_stress(thick) == pytest.approx(static_top_tension(thick) / (math.pi / 4 * (1.44 - 1.0)))
    assert mean_axial_stress(thick) < 355e6 and physical_limit_warnings(thick) == []
    assert physical_limit_warnings(sc.with_overrides({"tendon": {"yield_stress": 3e9}})) == []
    assert physical_limit_warnings(sc.with_overrides({"tendon": {"model": "spring"}})) == []
