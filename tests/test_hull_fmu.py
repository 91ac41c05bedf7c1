"""The hull FMU through fmpy: validation, equilibrium start, same numbers as the physics, rollback, errors."""
import math

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from fmus.hull.column_loads import StripKinematics
from fmus.hull.equilibrium import stable_equilibrium
from fmus.hull.fmu_modes import HINGE_MODE, PITCH_MODE
from fmus.hull.pitch_dynamics import RigidHull, SeaAtHull
from fmus.hull.properties import HullProperties
from orchestrator.engine.slave import FmuError, Slave

CASE2 = dict(mass=4.53e6, inertia_cm=1.71e6)
# the FMU takes a choice as its Integer code, as any importer sets it
FIXED, GIVEN = HINGE_MODE.code_of("fixed"), PITCH_MODE.code_of("given")


def strip_names(n, field):
    return [f"strip[{k}].{field}" for k in range(1, n + 1)]


def test_validate_and_units(built_fmus):
    assert validate_fmu(str(built_fmus["hull"])) == []
    with Slave(built_fmus["hull"], "hull") as s:
        assert s.variables["pitch"].unit == "rad"
        assert s.variables["inertia_cm"].unit == "kg.m2"
        assert s.variables["hinge_fx"].causality == "input"


def test_case2_starts_at_its_tilted_equilibrium(built_fmus):
    with Slave(built_fmus["hull"], "hull") as s:
        s.initialize(0.0, dict(CASE2, hinge_mode=FIXED))
        out = s.get(["pitch", "tension_demand", "buoyancy"])
        e = stable_equilibrium(HullProperties(**CASE2), 470.0)
        assert out["pitch"] == pytest.approx(e.pitch, abs=1e-12)
        assert out["tension_demand"] == pytest.approx(e.tension, rel=1e-9)
        # held at its equilibrium in still water, it stays there
        for k in range(20):
            s.do_step(k * 0.05, 0.05)
        assert s.get(["pitch"])["pitch"] == pytest.approx(e.pitch, abs=1e-9)


def drive(s, n, steps, h=0.05, k0=0):
    """``steps`` steps from step ``k0`` (the time goes on where the last step ended, as FMI 2.0 asks)."""
    vin = s.vrs(["eta", "eta_rate"] + strip_names(n, "u") + strip_names(n, "du"))
    vout = s.vrs(["hinge_x", "hinge_y", "pitch", "pitch_rate", "reaction_fx", "reaction_fy", "dy_dfy"])
    rows = []
    for k in range(k0, k0 + steps):
        t = k * h
        u = 0.5 * math.cos(0.6 * t)
        du = -0.3 * math.sin(0.6 * t)
        s.set_real(vin, [0.8 * math.cos(0.6 * t), -0.48 * math.sin(0.6 * t)] + [u] * n + [du] * n)
        s.do_step(t, h)
        rows.append(s.get_real(vout))
    return np.array(rows)


def test_fmu_matches_physics_with_fixed_hinge(built_fmus, build_config):
    n = build_config.hull_strips
    with Slave(built_fmus["hull"], "hull") as s:
        s.initialize(0.0, dict(hinge_mode=FIXED, initial_pitch_mode=GIVEN, initial_pitch=0.01))
        rows = drive(s, n, 40)
    ref = RigidHull(HullProperties(n_strips=n), 470.0, 0.0, 0.01, hinge="fixed")
    du_prev = None
    for k in range(40):
        t = k * 0.05
        du = np.full(n, -0.3 * math.sin(0.6 * t))
        # the FMU extrapolates the accelerations with their backward difference from the last step
        rates = (None, None) if du_prev is None else ((du - du_prev) / 0.05, np.zeros(n))
        sea = SeaAtHull(0.8 * math.cos(0.6 * t), -0.48 * math.sin(0.6 * t),
                        StripKinematics(np.full(n, 0.5 * math.cos(0.6 * t)), np.zeros(n), du, np.zeros(n), *rates))
        ref.advance(0.05, sea=sea)
        du_prev = du
    assert rows[-1][2] == pytest.approx(ref.q[2], abs=1e-14)
    assert rows[-1][5] == pytest.approx(ref.reaction[1], rel=1e-12)


@pytest.mark.parametrize("mode", ["fixed", "free"])
def test_state_saved_stepped_restored_stepped_is_identical(built_fmus, build_config, mode):
    n = build_config.hull_strips
    with Slave(built_fmus["hull"], "hull") as s:
        # Case 2: heavy enough to move as a free body for a few steps under a held hinge force
        s.initialize(0.0, dict(CASE2, hinge_mode=HINGE_MODE.code_of(mode)))
        s.set(dict(hinge_fx=s.get(["tension_demand"])["tension_demand"]))
        drive(s, n, 5)
        st = s.get_state()
        first = drive(s, n, 10, k0=5)
        s.set_state(st)
        again = drive(s, n, 10, k0=5)
        assert np.array_equal(first, again)
        # and once more through serialisation
        s.free_state(st)


def test_broken_assumption_discards_with_message(built_fmus):
    """With ``stop_on_submergence`` a 25 m crest (20 m freeboard) stops the step with the time and the
    face; by default the hull goes on, its top_wet output on, and the buoyancy capped at the whole
    (scaled) volume."""
    with Slave(built_fmus["hull"], "hull") as s:
        s.initialize(0.0, dict(hinge_mode=FIXED, stop_on_submergence=True))
        s.do_step(0.0, 0.05)
        s.set(dict(eta=25.0))
        with pytest.raises(FmuError) as err:
            s.do_step(0.05, 0.05)
        assert err.value.status == "DISCARD"
        assert "hull top under water" in str(err.value) and "t = 0.05 s" in str(err.value)
    with Slave(built_fmus["hull"], "hull") as s:
        s.initialize(0.0, dict(hinge_mode=FIXED))
        s.do_step(0.0, 0.05)
        assert s.get(["top_wet", "bottom_dry"]) == {"top_wet": 0.0, "bottom_dry": 0.0}
        s.set(dict(eta=25.0))
        s.do_step(0.05, 0.05)
        out = s.get(["top_wet", "buoyancy"])
        assert out["top_wet"] == 1.0
        assert out["buoyancy"] == pytest.approx(1025 * 9.81 * 0.25 * math.pi * 15.0**2 * 50.0, rel=1e-12)


@pytest.mark.parametrize("params,name", [(dict(volume_factor=-1.0), "volume_factor"),
                                         (dict(mass=0.0), "mass"),
                                         (dict(initial_pitch_mode=7), "initial_pitch_mode")])
def test_bad_parameters_refused(built_fmus, params, name):
    s = Slave(built_fmus["hull"], "hull_bad")
    try:
        with pytest.raises(FmuError, match=f"parameter {name} = "):
            s.initialize(0.0, params)
    finally:
        s.close()


def test_buoyancy_takes_the_elevation_at_the_hulls_waterline(built_fmus):
    """The paper's eq. 33 takes eta at the hull: where its axis crosses the mean water level, at
    y = Y + (d - X) tan(phi), not at y = 0. A Case 2 hull tilted to its equilibrium, 20 m off, in the
    hull FMU's own sea: its buoyancy output is the hydrostatics at the elevation there (and differs
    from the one at y = 0 by more than rounding), and the waves FMU gives the same elevation at hull_y."""
    from fmus.hull.hydrostatics import hydrostatics, waterline_surge
    from fmus.waves.sea_parameters import SEA_PARAMETERS, make_wave_field, sea_fmi_values
    sea = {p.name: p.default for p in SEA_PARAMETERS}
    sea.update(Hs=9.0, ramp_time=0.0, seed=3)
    field = make_wave_field(sea)
    props = HullProperties(**CASE2)
    e = stable_equilibrium(props, 470.0)
    t = 37.0
    with Slave(built_fmus["hull"], "hull") as s:
        s.initialize(t, dict(CASE2, hinge_mode=FIXED, initial_surge=20.0, local_waves=True,
                             **{"waves_" + k: v for k, v in sea_fmi_values(sea).items()}))
        s.do_step(t, 1e-9)
        out = s.get(["waterline_y", "buoyancy", "pitch", "hinge_x", "hinge_y"])
    y_wl = waterline_surge(500.0, out["hinge_x"], out["hinge_y"], out["pitch"])
    assert out["waterline_y"] == pytest.approx(20.0 + 30.0 * math.tan(e.pitch), rel=1e-9)
    assert y_wl == pytest.approx(out["waterline_y"], rel=1e-12)
    eta_hull, eta_0 = float(field.elevation(y_wl, t + 1e-9)), float(field.elevation(0.0, t + 1e-9))
    at_hull = hydrostatics(props, out["hinge_x"], out["pitch"], eta_hull).buoyancy
    at_origin = hydrostatics(props, out["hinge_x"], out["pitch"], eta_0).buoyancy
    assert abs(eta_hull - eta_0) > 0.1
    assert out["buoyancy"] == pytest.approx(at_hull, rel=1e-9)
    assert abs(out["buoyancy"] - at_origin) > 1e3 * abs(at_hull) * 1e-9
    with Slave(built_fmus["waves"], "waves") as w:
        w.initialize(0.0, {**sea_fmi_values(sea), "hull_y": y_wl})
        w.do_step(0.0, t)
        assert w.get(["eta_hull"])["eta_hull"] == pytest.approx(float(field.elevation(y_wl, t)), abs=1e-12)
        assert w.get(["eta"])["eta"] == pytest.approx(float(field.elevation(0.0, t)), abs=1e-12)


def test_lateral_mass_is_the_hull_mass_plus_the_columns_added_mass(built_fmus):
    """M_YY = M + m_a L_HS cos^2(phi) (the added mass acts normal to the axis), what the engine's
    ``auto`` coupling choice takes; M alone with added_mass = "none"."""
    props = HullProperties(**CASE2)
    e = stable_equilibrium(props, 470.0)
    L = 30.0 / math.cos(e.pitch)
    for ca, want in ((0, 4.53e6 + props.added_mass_per_length * L * math.cos(e.pitch) ** 2), (3, 4.53e6)):
        with Slave(built_fmus["hull"], "hull") as s:
            s.initialize(0.0, dict(CASE2, hinge_mode=FIXED, added_mass=ca))
            assert s.get(["lateral_mass"])["lateral_mass"] == pytest.approx(want, rel=1e-9)
