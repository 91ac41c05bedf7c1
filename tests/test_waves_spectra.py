"""Spectra, Borgman partition and dispersion against closed forms."""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from fmus.common.checks import ParameterError
from fmus.waves.dispersion import wave_number
from fmus.waves.spectra import Jonswap, PiersonMoskowitz
from fmus.waves.wave_field import WaveField, make_spectrum

G = 9.81


def test_pm_constants_match_paper_and_hs():
    pm = PiersonMoskowitz(9.0)
    assert pm.A == pytest.approx(8.1e-3 * G**2, rel=1e-15)
    assert pm.B == pytest.approx(3.11 / 81.0, rel=1e-15)
    # The paper's rounded constants give 4 sqrt(m0) = Hs sqrt(8.1e-3 g^2 16 / (4 * 3.11)).
    expected = math.sqrt(8.1e-3 * G**2 * 16 / (4 * 3.11))
    assert 4 * math.sqrt(pm.m0()) / 9.0 == pytest.approx(expected, rel=1e-12)
    assert abs(expected - 1) < 2e-3
    # m0 closed form against quadrature of the density
    m0, _ = quad(lambda w: float(pm.density(w)), 0.05, 50, limit=200)
    assert m0 == pytest.approx(pm.m0(50.0), rel=1e-8)


@pytest.mark.parametrize("spectrum", [PiersonMoskowitz(9.0), PiersonMoskowitz(15.0),
                                      Jonswap(9.0, 12.0, 3.3), Jonswap(15.0, 16.0, 7.0)],
                         ids=repr)
def test_borgman_bands_carry_equal_energy(spectrum):
    wf = WaveField(spectrum, n_components=100, omega_max=2 * math.pi)
    edges = wf.partition_edges
    band = np.array([quad(lambda w: float(spectrum.density(w)), a, b, limit=200,
                          epsabs=0, epsrel=1e-12)[0] for a, b in zip(edges[:-1], edges[1:])])
    assert band.sum() == pytest.approx(wf.m0, rel=1e-9)
    np.testing.assert_allclose(band, wf.m0 / 100, rtol=1e-7)
    # each component sits inside its band and the amplitudes carry m0
    assert np.all((wf.omega > edges[:-1]) & (wf.omega < edges[1:]))
    assert np.sum(wf.amplitude**2 / 2) == pytest.approx(wf.m0, rel=1e-14)


def test_paper_partition_formula():
    """omega_n = (B / (ln(N/n) + B/F^4))^(1/4), eq. (42), for the 'upper' rule."""
    pm, N, F = PiersonMoskowitz(9.0), 50, 3.0
    wf = WaveField(pm, n_components=N, omega_max=F, frequency_rule="upper")
    n = np.arange(1, N + 1)
    np.testing.assert_allclose(wf.omega, (pm.B / (np.log(N / n) + pm.B / F**4)) ** 0.25, rtol=1e-14)
    assert wf.omega[-1] == pytest.approx(F, rel=1e-15)


def test_jonswap_gamma_one_is_pm_shape_and_normalised():
    pm = PiersonMoskowitz(9.0)
    tp = 2 * math.pi / pm.peak_frequency
    j1 = Jonswap(9.0, tp, 1.0)
    w = np.linspace(0.1, 5, 400)
    ratio = j1.density(w) / pm.density(w)
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-13)  # same shape
    # scale differs only by the paper's rounded constants (m0 = Hs^2/16 exactly for JONSWAP)
    assert ratio[0] == pytest.approx((9.0**2 / 16) / pm.m0(), rel=1e-12)
    for gamma in (1.0, 3.3, 7.0):
        j = Jonswap(9.0, 12.0, gamma)
        total, _ = quad(lambda x: float(j.density(x)), 0.05, 40, limit=400, points=[j.peak_frequency])
        assert j.m0() == 81 / 16
        # the tail above 40 rad/s holds m0 B / 40^4 ~ 4e-8 of the energy
        assert total == pytest.approx(81 / 16, rel=1e-7)
        assert float(j.cumulative(40.0)) == pytest.approx(total, rel=1e-9)
        # peak of the density is at 2 pi / Tp
        ws = np.linspace(0.3, 0.8, 200001)
        assert ws[np.argmax(j.density(ws))] == pytest.approx(2 * math.pi / 12.0, abs=1e-5)


def test_dispersion_limits_and_residual():
    w = np.geomspace(1e-3, 8.0, 500)
    for d in (1.0, 30.0, 500.0, 5000.0):
        k = wave_number(w, d, G)
        resid = np.abs(w**2 - G * k * np.tanh(k * d)) / w**2
        assert resid.max() < 4e-15
    # deep water: k -> omega^2/g when kd >> 1
    wd = np.array([2.0, 4.0, 6.0])
    np.testing.assert_allclose(wave_number(wd, 500.0, G), wd**2 / G, rtol=1e-14)
    # shallow water: k d << 1 -> k = omega / sqrt(g d) (1 + (kd)^2/6 + ...)
    ws, d = np.array([1e-3, 1e-2]), 10.0
    k = wave_number(ws, d, G)
    k0 = ws / math.sqrt(G * d)
    np.testing.assert_allclose(k, k0 * (1 + (k0 * d) ** 2 / 6), rtol=1e-8)


@pytest.mark.parametrize("kwargs,name", [
    (dict(spectrum=PiersonMoskowitz(9.0), n_components=0), "n_components"),
    (dict(spectrum=PiersonMoskowitz(9.0), omega_max=0.3), "omega_max"),
    (dict(spectrum=PiersonMoskowitz(9.0), depth=-5.0), "depth"),
    (dict(spectrum=PiersonMoskowitz(9.0), stretching="bogus"), "stretching"),
    (dict(spectrum=PiersonMoskowitz(9.0), seed=-1), "seed"),
])
def test_bad_parameters_name_parameter_value_and_range(kwargs, name):
    with pytest.raises(ParameterError) as err:
        WaveField(**kwargs)
    msg = str(err.value)
    assert err.value.name == name and name in msg and "allowed" in msg
    assert repr(kwargs[name] if name != "spectrum" else None) in msg or str(kwargs[name]) in msg


def test_bad_hs_refused():
    """Hs = 0 is calm water (no spectrum); a spectrum takes 1 mm and more (below, Hs^2 underflows)."""
    with pytest.raises(ParameterError, match=r"Hs = -1.0 m is out of range: allowed \[0.001, inf\)"):
        PiersonMoskowitz(-1.0)
    with pytest.raises(ParameterError, match=r"Hs = 6e-219 m is out of range"):
        PiersonMoskowitz(6e-219)


def test_the_dnv_default_gamma_follows_its_three_branches_continuously():
    """DNV-RP-C205 3.5.5: 5 up to Tp / sqrt(Hs) = 3.6, exp(5.75 - 1.15 r) between, 1 from 5 on; the
    middle branch meets both ends to 0.1 % (exp(1.61) = 5.003 at 3.6, exp(0) = 1 at 5)."""
    from fmus.waves.spectra import dnv_gamma
    assert dnv_gamma(9.0, 3.6 * 3.0) == 5.0 and dnv_gamma(4.0, 5.0 * 2.0) == 1.0
    assert dnv_gamma(9.0, 3.6 * 3.0 + 1e-9) == pytest.approx(5.0, rel=1e-3)
    assert dnv_gamma(4.0, 10.0 - 1e-9) == pytest.approx(1.0, rel=1e-6)
    assert dnv_gamma(9.0, 12.0) == pytest.approx(math.exp(5.75 - 1.15 * 4.0))
    s = make_spectrum("jonswap", 9.0, 12.0, 0.0)
    assert s.gamma == pytest.approx(math.exp(5.75 - 1.15 * 4.0))


@pytest.mark.parametrize("args, name", [(("pierson-moskowitz", 9.0, 12.0), "Tp"),
                                        (("pierson-moskowitz", 9.0, 0.0, 2.0), "gamma"),
                                        (("jonswap", 9.0, 12.0, 0.5), "gamma")])
def test_a_setting_the_spectrum_would_ignore_is_refused(args, name):
    from fmus.common.checks import ParameterError
    with pytest.raises(ParameterError) as e:
        make_spectrum(*args)
    assert e.value.name == name


def test_every_command_takes_the_sea_state_options():
    from orchestrator.cli import main, make_parser
    p = make_parser()
    for cmd in (["run", "case1"], ["export-ssp", "case1"], ["ensemble", "case1", "--seeds", "1"]):
        a = p.parse_args(cmd + ["--spectrum", "jonswap", "--gamma", "auto"])
        assert (a.spectrum, a.gamma) == ("jonswap", "auto")
    assert main(["run", "case1", "--tp", "12", "--duration", "1"]) == 2       # PM has no Tp: refused, not ignored
    assert main(["run", "case1", "--spectrum", "jonswap", "--tp", "-1", "--duration", "1"]) == 2
    assert main(["run", "case1", "--spectrum", "jonswap", "--gamma", "x", "--duration", "1"]) == 2


@pytest.mark.parametrize("name", ["pm_hs9", "jonswap_hs6_tp12_g3.3", "jonswap_hs6_tp12_g1", "jonswap_hs9_tp12_default",
                                  "jonswap_hs4_tp9_default"])
def test_our_spectra_are_mhkits(name):
    """Against MHKiT 1.1.2's (tests/data/mhkit_spectra.npz, tests/data/record_mhkit_reference.py): within
    0.5 % wherever the density is above a thousandth of its peak. What is left is each side's
    normalisation: the paper's PM constants give 4 sqrt(m0) = 1.0012 Hs (0.24 % in density, plus the
    peak period rounded to 15.011 s), and MHKiT's JONSWAP normalises by Goda's approximation (its Hs
    comes out 0.12 % high), ours by integration; gamma = 1 agrees to 1e-6. The cases with MHKiT's
    default gamma check ours (gamma = 0: DNV-RP-C205 / IEC) to the same 0.5 %: a gamma off by 0.1
    would move the peak by 3 %."""
    from pathlib import Path
    d = np.load(Path(__file__).parent / "data" / "mhkit_spectra.npz")
    f = d["f_Hz"]
    tp, hs, gamma = d[name + "_params"]
    s = make_spectrum("pierson-moskowitz", hs) if name.startswith("pm") else \
        make_spectrum("jonswap", hs, tp, 0.0 if np.isnan(gamma) else gamma)
    ours = s.density(2 * np.pi * f) * 2 * np.pi          # m^2 s/rad -> m^2/Hz
    theirs = d[name]
    sel = theirs > 1e-3 * theirs.max()
    assert np.max(np.abs(ours[sel] / theirs[sel] - 1)) < 0.005
    assert f[np.argmax(ours)] == f[np.argmax(theirs)]


def test_a_regular_wave_has_its_height_and_period_and_a_breaking_one_is_refused():
    from fmus.waves.sea_parameters import SEA_PARAMETERS, make_wave_field
    v = {p.name: p.default for p in SEA_PARAMETERS}
    w = make_wave_field({**v, "spectrum": "regular", "Hs": 6.0, "Tp": 12.0})
    t = np.linspace(0, 24, 97)
    eta = w.elevation(0.0, t)
    assert eta.max() == pytest.approx(3.0, rel=1e-12) and eta.min() == pytest.approx(-3.0, rel=1e-12)
    assert eta[0] == pytest.approx(3.0) and eta[48] == pytest.approx(3.0)        # a crest every 12 s
    k = wave_number(np.array([2 * np.pi / 12.0]), 500.0, 9.81)[0]
    assert w.elevation(np.pi / k, 0.0) == pytest.approx(-3.0)                       # a trough half a length on
    with pytest.raises(ParameterError, match="too steep"):
        make_wave_field({**v, "spectrum": "regular", "Hs": 25.0, "Tp": 5.0})
    with pytest.raises(ParameterError, match="Tp"):
        make_wave_field({**v, "spectrum": "regular", "Hs": 6.0, "Tp": 0.0})


def test_a_given_elevation_record_is_reproduced_and_a_table_spectrum_keeps_its_energy():
    from fmus.waves.sea_parameters import SEA_PARAMETERS, make_wave_field
    from fmus.waves.spectra import TabulatedSpectrum
    v = {**{p.name: p.default for p in SEA_PARAMETERS}, "Hs": 0.0}     # a record or a table sets its own Hs
    t = np.arange(0.0, 300.0, 0.5)
    rec = 1.5 * np.cos(2 * np.pi * t / 12.5) + 0.7 * np.sin(2 * np.pi * t / 7.5 + 0.3) + 0.2
    series = " ".join(f"{a:.17g}:{b:.17g}" for a, b in zip(t + 10.0, rec))
    w = make_wave_field({**v, "spectrum": "series", "elevation_series": series})
    np.testing.assert_allclose(w.elevation(0.0, t + 10.0), rec - rec.mean(), atol=1e-12)
    # a table of the PM spectrum of Hs 9 m: its energy up to omega_max and its partition, exactly
    pm = PiersonMoskowitz(9.0)
    om = np.linspace(0.05, 2 * np.pi, 4000)
    tab = TabulatedSpectrum(om / (2 * np.pi), pm.density(om) * 2 * np.pi)
    assert tab.m0(2 * np.pi) == pytest.approx(pm.m0(2 * np.pi), rel=1e-5)
    lv = np.array([0.05, 0.5, 0.95]) * tab.m0()
    np.testing.assert_allclose(tab.cumulative(tab.partition(lv)), lv, rtol=1e-12)
    table = " ".join(f"{a:.9g}:{b:.9g}" for a, b in zip(om / (2 * np.pi), pm.density(om) * 2 * np.pi))
    field = make_wave_field({**v, "spectrum": "table", "spectrum_table": table})
    assert field.m0 == pytest.approx(pm.m0(2 * np.pi), rel=1e-5)
    with pytest.raises(ParameterError, match="spectrum_table"):
        make_wave_field({**v, "spectrum": "jonswap", "spectrum_table": table})
    with pytest.raises(ParameterError, match="uniformly"):
        make_wave_field({**v, "spectrum": "series", "elevation_series": "0:0 1:1 3:0 4:1 5:0 6:1 7:0 8:1"})
    # a seed or a component count beside a sea without random phases, an Hs beside a table or a record:
    # each would be accepted and ignored
    for kind, extra in (("regular", {"Tp": 10.0, "Hs": 2.0}), ("series", {"elevation_series": series})):
        for key, value in (("seed", 5), ("n_components", 50), ("frequency_rule", "upper")):
            with pytest.raises(ParameterError, match=rf"{key} = .* is not used: allowed its default .* with spectrum = "
                                                     rf"{kind}, which does not read it"):
                make_wave_field({**v, "spectrum": kind, **extra, key: value})
    with pytest.raises(ParameterError, match=r"omega_max = 3.0 rad/s is not used: .* with spectrum = regular"):
        make_wave_field({**v, "spectrum": "regular", "Tp": 10.0, "Hs": 2.0, "omega_max": 3.0})
    with pytest.raises(ParameterError, match=r"Hs = 9.0 m is not used: allowed 0 with spectrum = table"):
        make_wave_field({**v, "Hs": 9.0, "spectrum": "table", "spectrum_table": table})
    with pytest.raises(ParameterError, match=r"Hs = 9.0 m is not used: allowed 0 with spectrum = series"):
        make_wave_field({**v, "Hs": 9.0, "spectrum": "series", "elevation_series": series})


def test_a_sea_steeper_than_dnvs_limit_is_refused():
    """DNV-RP-C205 3.5.5.4: 2 pi Hs / (g Tp^2) at most 1/15 up to Tp = 8 s, 1/25 from 15 s. Hs 15 m at
    Tp 3 s would break; the paper's PM sea of Hs 9 m (Tp 15 s, steepness 0.026) and a JONSWAP of Hs 9 m at
    12 s (0.040 against 0.051) do not."""
    from fmus.waves.wave_field import steepness_limit
    with pytest.raises(ParameterError, match="too steep for its peak period"):
        make_spectrum("jonswap", 15.0, 3.0)
    assert steepness_limit(8.0) == pytest.approx(1 / 15) and steepness_limit(15.0) == pytest.approx(1 / 25)
    assert steepness_limit(11.5) == pytest.approx(0.5 * (1 / 15 + 1 / 25))
    make_spectrum("jonswap", 9.0, 12.0)
    hs_max = steepness_limit(10.0) * 9.81 * 100.0 / (2 * math.pi)
    make_spectrum("jonswap", 0.999 * hs_max, 10.0)
    with pytest.raises(ParameterError):
        make_spectrum("jonswap", 1.001 * hs_max, 10.0)


def test_the_applied_sea_of_a_table_and_of_a_record_is_their_own():
    """A table's Hs is 4 sqrt(m0) of its linear pieces (0.05 Hz apart: m0 = 0.05 (10 + 20) / 2 +
    0.05 (20 + 5) / 2 = 1.375 m^2), its peak the largest ordinate; a record's is 4 times its standard
    deviation (a sine of amplitude 2 m: 4 sqrt(2) m); waves.Hs, which neither uses, is not reported."""
    from fmus.waves.sea_parameters import SEA_PARAMETERS, applied_sea
    base = {p.name: p.default for p in SEA_PARAMETERS}
    sea = applied_sea({**base, "spectrum": "table", "Tp": 0.0, "Hs": 9.0, "spectrum_table": "0.05:10 0.1:20 0.15:5"})
    assert sea["Hs_m"] == pytest.approx(4 * math.sqrt(1.375), rel=1e-12)
    assert sea["peak_frequency_Hz"] == pytest.approx(0.1) and sea["Tp_s"] == pytest.approx(10.0)
    t = np.arange(0.0, 100.0, 0.5)
    series = " ".join(f"{a:g}:{2 * math.sin(2 * math.pi * a / 10):.15g}" for a in t)
    sea = applied_sea({**base, "spectrum": "series", "Tp": 0.0, "Hs": 9.0, "elevation_series": series})
    assert sea["Hs_m"] == pytest.approx(4 * math.sqrt(2.0), rel=1e-9) and sea["Tp_s"] is None
