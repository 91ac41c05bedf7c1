"""Each FMU alone in fmpy's simulate_fmu, driven by the example CSV files of examples/fmus/ (the same runs as
the `fmpy simulate` commands in docs/other-tools.md), against closed forms."""
import math
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv

from fmus.hull.properties import HullProperties
from fmus.tendon.beam import BeamTendon
from fmus.tendon.properties import TendonProperties
from fmus.waves.wave_field import WaveField, make_spectrum

EXAMPLES = Path(__file__).parents[1] / "examples" / "fmu-inputs"


@pytest.fixture(scope="module")
def fmu(built_fmus):
    return lambda name: str(built_fmus[name])


def run(path, csv, stop, dt, outputs, start=None):
    return simulate_fmu(path, start_values=start or {}, input=read_csv(str(EXAMPLES / csv)), stop_time=stop,
                        output_interval=dt, output=outputs)


def test_beam_tendon_pulled_sideways_takes_the_taut_string_deflection(fmu):
    """100 kN lateral pull at the top, ramped over 100 s and held: the static deflection of a string with
    the tendon's effective tension, y(s) = F int_0^s ds / Te; the bending stiffness (EI / (Te l^2) = 1e-4)
    and the drag-damped remnant of the ramp leave less than 0.5 %."""
    r = run(fmu("beam"), "tendon_pull.csv", 400.0, 0.05, ["hinge_y", "probe_y"])
    b = BeamTendon(TendonProperties())
    s = np.concatenate([[0.0], b.s])
    te = np.concatenate([[b.effective_tension(5.33e7)[0]], b.effective_tension(5.33e7)])
    inv = np.concatenate([[0.0], np.cumsum(np.diff(s) * 0.5 * (1 / te[1:] + 1 / te[:-1]))])
    y_top, y_282 = 1e5 * inv[-1], 1e5 * np.interp(282.0, s, inv)
    assert r["hinge_y"][-1] == pytest.approx(y_top, rel=0.005)
    assert r["probe_y"][-1] == pytest.approx(y_282, rel=0.005)


def test_spring_tendon_lies_on_the_line_of_its_force(fmu):
    r = run(fmu("spring"), "tendon_pull.csv", 400.0, 0.5, ["hinge_y", "hinge_x"])
    # massless and inextensible: y / x = Fy / Fx at every step, |(x, y)| = L
    assert r["hinge_y"][-1] == pytest.approx(470.0 * 1e5 / math.hypot(5.33e7, 1e5), rel=1e-9)
    assert math.hypot(r["hinge_x"][-1], r["hinge_y"][-1]) == pytest.approx(470.0, rel=1e-12)


def test_hull_held_still_pulls_with_its_buoyancy_less_its_weight(fmu):
    """Prescribed hinge at rest (the first 10 s of hull_motion.csv), still water: the reaction on the tendon
    is rho g f_V pi R^2 (d - h) - M g for the upright Case 1 hull (453 kg, volume factor 0.25)."""
    r = run(fmu("hull"), "hull_motion.csv", 60.0, 0.05, ["reaction_fx", "reaction_fy", "pitch", "hinge_y"],
            start={"mass": 453.0, "inertia_cm": 171.0})
    p = HullProperties(mass=453.0, inertia_cm=171.0)
    expect = p.water_density * p.g * p.volume_factor * math.pi * (p.outer_diameter / 2) ** 2 * 30.0 - 453.0 * p.g
    still = r["time"] < 9.9
    np.testing.assert_allclose(r["reaction_fx"][still][1:], expect, rtol=1e-9)
    assert np.all(np.abs(r["pitch"][still]) < 1e-12)
    # then it follows the 1 m surge (one step behind: simulate_fmu sets the inputs at the step's start)
    late = r["time"] > 20
    assert np.max(np.abs(r["hinge_y"][late])) == pytest.approx(1.0, abs=0.01)
    assert np.all(np.isfinite(r["reaction_fy"]))


def test_waves_fmu_alone_gives_the_wave_field_of_the_physics(fmu):
    r = run(fmu("waves"), "waves_stations.csv", 60.0, 0.1, ["eta", "station[1].u", "station[3].u"],
            start={"Hs": 9.0, "seed": 3})
    wf = WaveField(make_spectrum("pierson-moskowitz", 9.0), n_components=200, omega_max=2 * math.pi, depth=500.0,
                   seed=3, ramp_time=0.0)
    t = r["time"][10:]
    eta = np.array([wf.elevation(0.0, tt) for tt in t]).ravel()
    np.testing.assert_allclose(r["eta"][10:], eta, rtol=1e-9, atol=1e-9)
    for col, x in (("station[1].u", 470.0), ("station[3].u", 282.0)):
        u = np.array([wf.kinematics(np.array([x]), np.array([0.0]), tt).u[0] for tt in t])
        np.testing.assert_allclose(r[col][10:], u, rtol=1e-9, atol=1e-12)


def test_every_fmu_has_a_default_experiment_and_its_parameters_declared_ranges(fmu):
    """A plain `fmpy simulate` runs one minute at 0.05 s (not fmpy's 1 s); every parameter declared
    with a numeric range carries it as min/max, so an importer's dialog can refuse a bad value."""
    from fmpy import read_model_description

    from fmus.common.parameters import declared
    from fmus.waves.sea_parameters import SEA_PARAMETERS
    for name, props, prefix in (("hull", declared(HullProperties, fmi_only=True), ""),
                                ("beam", declared(TendonProperties, fmi_only=True), ""),
                                ("waves", SEA_PARAMETERS, ""), ("hull", SEA_PARAMETERS, "waves_")):
        md = read_model_description(fmu(name))
        ex = md.defaultExperiment
        assert (float(ex.startTime), float(ex.stopTime), float(ex.stepSize)) == (0.0, 60.0, 0.05)
        by_name = {v.name: v for v in md.modelVariables}
        checked = 0
        for p in props:
            if p.kind not in (int, float) or prefix + p.name not in by_name:
                continue
            v = by_name[prefix + p.name]
            for bound, attr in ((p.lo, "min"), (p.hi, "max")):
                got = getattr(v, attr)
                if isinstance(bound, (int, float)):
                    assert got is not None and float(got) == pytest.approx(float(bound)), (name, p.name, attr)
                    checked += 1
                else:
                    assert got is None, (name, p.name, attr)     # a bound naming another parameter
        assert checked >= 4, name


def test_every_choice_of_every_fmu_is_an_integer_code_that_any_importer_sets(fmu):
    """fmpy's SSP runner sets no String: every parameter that chooses among names is an Integer whose
    description gives each code, in every FMU that declares it (the body FMUs' waves_* copies too); only
    free text (tables, records) stays a String. Set through plain fmpy, the code chooses the sea."""
    from fmpy import read_model_description

    from fmus.common.parameters import choice_codes, declared
    from fmus.hull.fmu_modes import HULL_MODES
    from fmus.waves.sea_parameters import SEA_PARAMETERS
    groups = {"hull": [(declared(HullProperties, fmi_only=True), ""), (HULL_MODES, ""), (SEA_PARAMETERS, "waves_")],
              "beam": [(declared(TendonProperties, fmi_only=True), ""), (SEA_PARAMETERS, "waves_")],
              "waves": [(SEA_PARAMETERS, "")]}
    free_text = {"current_table", "spectrum_table", "elevation_series"}
    for name, decls in groups.items():
        by_name = {v.name: v for v in read_model_description(fmu(name)).modelVariables}
        strings = {v.name for v in by_name.values() if v.type == "String"}
        assert strings == {p + t for _, p in decls for t in free_text if p + t in by_name}, name
        choices = [(prefix + p.name, p) for ps, prefix in decls for p in ps if p.choices]
        assert choices, name
        for var, p in choices:
            v = by_name[var]
            assert (v.type, int(v.start), int(v.min), int(v.max)) == ("Integer", p.choices.index(p.default), 0,
                                                                       len(p.choices) - 1), var
            assert choice_codes(p) in v.description, var
    # the JONSWAP code through fmpy alone gives the JONSWAP sea of the physics
    r = run(fmu("waves"), "waves_stations.csv", 20.0, 0.1, ["eta"],
            start={"Hs": 6.0, "Tp": 10.0, "spectrum": 1, "seed": 3})
    wf = WaveField(make_spectrum("jonswap", 6.0, 10.0, 3.3), n_components=200, omega_max=2 * math.pi,
                   depth=500.0, seed=3, ramp_time=0.0)
    t = r["time"][10:]
    np.testing.assert_allclose(r["eta"][10:], wf.elevation(0.0, t), rtol=1e-9, atol=1e-9)
