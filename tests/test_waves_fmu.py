"""The waves FMU through fmpy: validation, same numbers as the physics, errors, rollback."""

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from fmus.waves.spectra import PiersonMoskowitz
from fmus.waves.wave_field import WaveField
from orchestrator.engine.slave import FmuError, Slave


@pytest.fixture
def waves(built_fmus):
    s = Slave(built_fmus["waves"], "waves")
    yield s
    s.close()


def station_names(n, field):
    return [f"station[{i}].{field}" for i in range(1, n + 1)]


def test_fmpy_validate_reports_no_problem(built_fmus):
    assert validate_fmu(str(built_fmus["waves"])) == []


def test_units_and_station_count_declared(waves, build_config):
    n = build_config.n_stations
    assert waves.has(f"station[{n}].u") and not waves.has(f"station[{n + 1}].u")
    assert waves.variables["station[1].u"].unit == "m/s"
    assert waves.variables["station[1].du"].unit == "m/s2"
    assert waves.variables["eta"].unit == "m"
    assert waves.variables["Hs"].unit == "m"


def test_fmu_matches_physics_module(waves, build_config):
    n = build_config.n_stations
    params = dict(Hs=9.0, seed=17, n_components=150, omega_max=5.0, depth=500.0)
    x = np.linspace(10.0, 505.0, n)  # includes points above the MWL (Wheeler)
    y = np.linspace(-20.0, 20.0, n)
    waves.initialize(0.0, params, inputs=dict(zip(station_names(n, "x"), x)) | dict(zip(station_names(n, "y"), y)))
    ref = WaveField(PiersonMoskowitz(9.0), n_components=150, omega_max=5.0, depth=500.0, seed=17)
    out = {f: waves.vrs(station_names(n, f)) for f in ("u", "w", "du", "dw")}
    eta_vr = waves.vrs(["eta"])
    h = 0.05
    for step in range(40):
        t = step * h
        waves.do_step(t, h)
        kin = ref.kinematics(x, y, t + h)
        for f, vr in out.items():
            np.testing.assert_allclose(waves.get_real(vr), getattr(kin, f), rtol=0, atol=1e-13)
        assert waves.get_real(eta_vr)[0] == pytest.approx(float(ref.elevation(0.0, t + h)), abs=1e-14)


def test_state_rollback_reproduces(waves, build_config):
    n = build_config.n_stations
    waves.initialize(0.0, dict(Hs=9.0))
    vr = waves.vrs(station_names(n, "u") + ["eta"])
    waves.do_step(0.0, 0.1)
    s = waves.get_state()
    waves.do_step(0.1, 0.1)
    first = waves.get_real(vr)
    waves.set_state(s)
    waves.do_step(0.1, 0.1)
    assert np.array_equal(first, waves.get_real(vr))


def test_calm_water(waves, build_config):
    waves.initialize(0.0, dict(Hs=0.0))
    waves.do_step(0.0, 1.0)
    vr = waves.vrs(station_names(build_config.n_stations, "u") + ["eta"])
    assert not np.any(waves.get_real(vr))


@pytest.mark.parametrize("params,name", [
    (dict(Hs=-1.0), "Hs"),
    (dict(n_components=0), "n_components"),
    (dict(omega_max=0.2), "omega_max"),
    (dict(depth=-10.0), "depth"),
    (dict(stretching=3), "stretching"),
])
def test_bad_parameters_refused_with_message(built_fmus, params, name):
    s = Slave(built_fmus["waves"], "waves_bad")
    try:
        with pytest.raises(FmuError) as err:
            s.initialize(0.0, params)
        msg = str(err.value)
        value = next(iter(params.values()))
        assert f"parameter {name} = {value!r}" in msg and "allowed" in msg, msg
        assert "ExitInitializationMode" in msg
    finally:
        s.close()


def test_two_instances_in_one_process_are_independent(built_fmus, build_config):
    a, b = Slave(built_fmus["waves"], "a"), Slave(built_fmus["waves"], "b")
    try:
        a.initialize(0.0, dict(seed=1))
        b.initialize(0.0, dict(seed=2))
        vr = a.vrs(["eta"])
        a.do_step(0.0, 5.0)
        b.do_step(0.0, 5.0)
        ea, eb = a.get_real(vr)[0], b.get_real(vr)[0]
        assert ea == pytest.approx(float(WaveField(PiersonMoskowitz(9.0), seed=1).elevation(0.0, 5.0)), abs=1e-14)
        assert eb == pytest.approx(float(WaveField(PiersonMoskowitz(9.0), seed=2).elevation(0.0, 5.0)), abs=1e-14)
    finally:
        a.close()
        b.close()
