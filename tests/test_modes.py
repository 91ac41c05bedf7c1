"""The linearised modes of the coupled system: against an independent eigenproblem of the tendon, against
the free vibrations of the monolithic reference and of the co-simulation, and the CLI."""
import math

import numpy as np
import pytest

from fmus.tendon.beam import BeamTendon
from fmus.tendon.properties import TendonProperties
from orchestrator.cli import main
from orchestrator.reference.modes import natural_modes
from orchestrator.reference.monolithic import MonolithicTLP
from orchestrator.analysis.response_statistics import peak_frequencies, welch_psd
from orchestrator.app.scenario import load_scenario


def test_case1_beam_modes_match_the_tendon_eigenproblem_with_the_hull_as_a_top_mass():
    """Case 1's hull without added mass is upright, light and stiff in pitch: its surge mode is the
    tendon's first lateral mode with the hull's 453 kg at the top, from the beam's own stiffness matrix
    (another code path: BeamTendon.modes assembles K and M directly, natural_modes differentiates the
    monolithic residual). The pitch coupling through the hull's centre of mass shifts it by less than
    0.1 %."""
    res = natural_modes(load_scenario("case1").with_overrides({"hull": {"added_mass": "none"}}))
    w, _ = BeamTendon(TendonProperties()).modes(res.equilibrium_tension_N, top_fixed=False, extra_top_mass=453.0)
    f_tendon = w[:4] / (2 * math.pi)
    f_ours = [m.frequency_hz for m in res.modes[:4]]
    np.testing.assert_allclose(f_ours, f_tendon, rtol=1e-3)
    assert res.modes[0].label == "pendulum surge"
    assert [m.label for m in res.modes[1:4]] == ["tendon 1", "tendon 2", "tendon 3"]
    assert res.equilibrium_pitch_rad == 0.0


def _free_vibration_peaks(sc, T, dt=0.05):
    m = MonolithicTLP.from_scenario(sc, dt=dt)
    y, p = [], []
    for _ in range(int(round(T / dt))):
        m.step()
        o = m.sample()
        y.append(o.hinge_y)
        p.append(o.pitch)
    ps, pp = welch_psd(np.array(y), dt, T), welch_psd(np.array(p), dt, T)
    return ps, pp


@pytest.mark.parametrize("case,T", [("case1", 400.0), ("case2", 400.0)])
def test_modes_agree_with_free_vibration_psd_peaks_of_the_monolithic_reference(case, T):
    sc = load_scenario(case).with_overrides({"run": {"forcing": "none", "initial_offset": 1.0}})
    res = natural_modes(sc)
    ps, pp = _free_vibration_peaks(sc, T)
    fs = res.dominant("surge").frequency_hz
    near = min(peak_frequencies(ps, f_min=2.5 * ps.df), key=lambda f: abs(f - fs))
    assert abs(near - fs) <= ps.df, (near, fs, ps.df)
    if case == "case2":
        # the tilted heavy hull's pitch mode (0.14 Hz) shows in the pitch PSD
        fp = res.dominant("pitch").frequency_hz
        near = min(peak_frequencies(pp, f_min=2.5 * pp.df), key=lambda f: abs(f - fp))
        assert abs(near - fp) <= pp.df, (near, fp, pp.df)


def test_spring_modes_are_a_pendulum_with_the_hulls_pitch_coupling():
    """Massless spring, Case 2: surge within 2 % of the pendulum sqrt(T / (L M_YY)), M_YY the hull's
    lateral mass at the hinge with the column's added mass (the tilted hull's pitch coupling lowers it).
    Case 1: without the added mass the spring's surge is far from the beam's (2.4 against 0.18 Hz: the
    paper's effect 1); with it (the default) the hull's 5.4e6 kg of added mass dwarfs the tendon's
    0.2e6 kg, and the spring's pendulum is within 1 % of the beam's."""
    sc = load_scenario("case2").with_overrides({"tendon": {"model": "spring"}})
    res = natural_modes(sc)
    hp = sc.hull_properties()
    L_HS = 30.0 / math.cos(res.equilibrium_pitch_rad)
    M_YY = hp.mass + hp.added_mass_per_length * L_HS * math.cos(res.equilibrium_pitch_rad) ** 2
    f_pend = math.sqrt(res.equilibrium_tension_N / 470.0 / M_YY) / (2 * math.pi)
    assert res.dominant("surge").frequency_hz == pytest.approx(f_pend, rel=0.02)
    assert res.dominant("surge").frequency_hz < f_pend
    light = {"hull": {"added_mass": "none"}}
    spring = {"tendon": {"model": "spring"}}
    c1 = load_scenario("case1")
    assert natural_modes(c1.with_overrides({**light, **spring})).dominant("surge").frequency_hz > \
        10 * natural_modes(c1.with_overrides(light)).dominant("surge").frequency_hz
    assert natural_modes(c1.with_overrides(spring)).dominant("surge").frequency_hz == \
        pytest.approx(natural_modes(c1).dominant("surge").frequency_hz, rel=0.01)


@pytest.mark.parametrize("case", ["case1", "case2"])
def test_labelled_modes_converge_as_the_tendon_mesh_doubles(case):
    """The labels come from the energy split, not from one mesh: the hull's pitch and its pendulum surge
    keep their names at 50, 100 and 200 nodes, their frequencies converge (the change halving or
    better as the mesh doubles, or below 1e-5 relative), and the first tendon mode sits near the
    pinned-pinned string's (0.367 Hz for Case 1's tension, 0.2 Hz for Case 2's)."""
    f = {"hull pitch": [], "pendulum surge": [], "tendon 1": []}
    for n in (50, 100, 200):
        res = natural_modes(load_scenario(case).with_overrides({"build": {"tendon_nodes": n}}), n_modes=6)
        labels = [m.label for m in res.modes]
        assert labels[:3] == ["pendulum surge", "hull pitch", "tendon 1"], labels
        for m in res.modes[:3]:
            f[m.label].append(m.frequency_hz)
        assert res.dominant("pitch").label == "hull pitch"
    for label, (a, b, c) in f.items():
        d1, d2 = abs(b - a), abs(c - b)
        assert d2 <= 0.5 * d1 or d2 <= 1e-5 * c, (label, a, b, c)


def test_modes_command_prints_the_frequencies_and_writes_json(tmp_path, capsys):
    out = tmp_path / "modes.json"
    assert main(["modes", "case2", "-n", "3", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    res = natural_modes(load_scenario("case2"))
    for m in res.modes[:3]:
        assert f"{m.frequency_hz:.5f}" in text
    import json
    d = json.loads(out.read_text())
    assert len(d["modes"][0]["shape"]) == len(d["heights_m"]) == 50
    assert main(["modes", "nonexistent"]) == 2


@pytest.mark.slow
def test_spring_cosimulation_of_case2_converges_and_rings_at_its_modes(built_fmus, tmp_path):
    """The heavy hull on the massless spring, under `auto` (the explicit exchange in which the tendon
    follows the hull: docs/coupling.md) and under the force/force scheme whose joint converges: the free
    vibration's PSD peaks sit on the linearised modes within the PSD's resolution in both (the
    motion/force Newton left force residuals of 7e7 N here), and the two records agree. 1200 s: the
    pendulum surge is at 0.0058 Hz with the column's added mass, and the peak search starts at 2.5 df."""
    from orchestrator.engine.cosimulation import CoSimulation
    from orchestrator.app.runner import fmu_paths
    T = 1200.0
    sc = load_scenario("case2").with_overrides({
        "tendon": {"model": "spring", "max_substep": 0.05}, "hull": {"max_substep": 0.05},
        "run": {"forcing": "none", "initial_offset": 1.0, "duration": T, "output_interval": 0.1}})
    paths = fmu_paths(built_fmus["waves"].parent, "spring")
    res = CoSimulation(sc, paths, tmp_path / "sp", progress=False).run()
    assert res.status == "completed", res.message
    assert res.diagnostics["coupling_scheme"] == "explicit-jacobi-tendon-motion"
    assert res.diagnostics["explicit_loop_gains"]["tendon-motion"] < 1e-3
    conv = CoSimulation(sc.with_overrides({"run": {"coupling": "ijcsa"}}), paths, tmp_path / "ij", progress=False).run()
    assert conv.status == "completed" and conv.diagnostics["max_coupling_residual"] < 1e-6      # m/s
    modes = natural_modes(sc)
    records = {}
    for name in ("sp", "ij"):
        d = np.genfromtxt(tmp_path / name / "timeseries.csv", delimiter=",", names=True)
        records[name] = d
        for col, kind in (("hull_surge_m", "surge"), ("hull_pitch_rad", "pitch")):
            p = welch_psd(d[col], 0.1, T)
            f = modes.dominant(kind).frequency_hz
            near = min(peak_frequencies(p, f_min=2.5 * p.df), key=lambda x: abs(x - f))
            assert abs(near - f) <= p.df, (name, col, near, f)
    # a damped free vibration does converge point by point: the two schemes' surge within 2 % (RMS; measured
    # 0.94 %, a broken exchange is tens of per cent off)
    a, b = records["sp"]["hull_surge_m"], records["ij"]["hull_surge_m"]
    err = np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(b ** 2))
    print(f"\nauto (explicit) against ijcsa, Case 2 spring free vibration: {100 * err:.3f} %")
    assert err < 0.02


def test_case2_pitch_mode_under_each_reading():
    """The Case 2 hull-pitch mode under each reading of the added mass: the paper's two readings (the
    default ``strip``, and ``lumped``) within 0.055-0.07 Hz, the paper's "about 0.06 Hz"; the volume-
    scaled added mass and none well above it (docs/model-decisions.md). Every reading finds the mode."""
    base = load_scenario("case2")
    f = {r: natural_modes(base.with_overrides({"hull": {"added_mass": r}})).dominant("pitch").frequency_hz
         for r in ("strip", "lumped", "scaled", "none")}
    assert natural_modes(base).dominant("pitch").frequency_hz == f["strip"]
    assert 0.055 <= f["lumped"] < f["strip"] <= 0.07
    assert 0.09 < f["scaled"] < f["none"]


@pytest.mark.parametrize("reading", ["strip", "lumped", "scaled", "none"])
@pytest.mark.parametrize("case", ["case1", "case2"])
def test_mode_labels_do_not_depend_on_how_many_modes_are_asked_for(case, reading):
    """Each mode's name comes from its own energy split among all the modes: the first two modes, the
    default eight and all of them carry the same names and frequencies, and the dominant pitch and
    surge modes are the same, under every reading of the added mass."""
    sc = load_scenario(case).with_overrides({"hull": {"added_mass": reading}})
    runs = [natural_modes(sc, n) for n in (2, 8, 10_000)]
    full = [(m.label, m.frequency_hz) for m in runs[-1].modes]
    for r in runs[:-1]:
        assert [(m.label, m.frequency_hz) for m in r.modes] == full[:len(r.modes)]
        for kind in ("pitch", "surge"):
            assert r.dominant(kind).frequency_hz == runs[-1].dominant(kind).frequency_hz
    assert sum(label == "hull pitch" for label, _ in full) <= 1
    assert sum(label == "pendulum surge" for label, _ in full) <= 1
