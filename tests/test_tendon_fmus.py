"""The beam and spring tendon FMUs through fmpy: one interface, rollback, errors, same numbers as the physics."""
import numpy as np
import pytest
from fmpy.validation import validate_fmu

from fmus.tendon.beam import BeamTendon
from fmus.common.fluid_kinematics import NodeKinematics
from fmus.tendon.properties import TendonProperties
from fmus.tendon.spring import SpringTendon
from orchestrator.engine.slave import FmuError, Slave

T = 5.3303e7


def interface_names(n):
    ins = ["hinge_fx", "hinge_fy"] + [f"node[{i}].{f}" for i in range(1, n + 1) for f in ("u", "w", "du", "dw")]
    outs = (["hinge_x", "hinge_y", "hinge_vx", "hinge_vy", "top_tension", "bottom_tension", "setdown",
             "probe_y", "kinetic_energy", "strain_energy"]
            + [f"d{a}_df{b}" for a in ("x", "y", "vx", "vy") for b in ("x", "y")]
            + [f"node[{i}].{f}" for i in range(1, n + 1) for f in ("y", "x")])
    return ins, outs


@pytest.mark.parametrize("name", ["beam", "spring"])
def test_validate_and_shared_interface(built_fmus, build_config, name):
    assert validate_fmu(str(built_fmus[name])) == []
    ins, outs = interface_names(build_config.tendon_nodes)
    with Slave(built_fmus[name], name) as s:
        for v in ins:
            assert s.variables[v].causality == "input", v
        for v in outs:
            assert s.variables[v].causality == "output", v
        assert s.variables["hinge_fx"].unit == "N" and s.variables["dy_dfy"].unit == "m/N"


def drive(slave, n, steps, h=0.05, fy=lambda k: 1e5 * np.sin(0.3 * k), u=0.5, k0=0):
    """``steps`` steps from step ``k0`` (the time goes on where the last step ended, as FMI 2.0 asks)."""
    vr_in = slave.vrs(["hinge_fx", "hinge_fy"] + [f"node[{i}].u" for i in range(1, n + 1)])
    _, outs = interface_names(n)
    vr_out = slave.vrs(outs)
    rows = []
    for k in range(k0, k0 + steps):
        slave.set_real(vr_in, [T, fy(k - k0)] + [u] * n)
        slave.do_step(k * h, h)
        rows.append(slave.get_real(vr_out))
    return np.array(rows)


@pytest.mark.parametrize("name", ["beam", "spring"])
def test_state_saved_stepped_restored_stepped_is_identical(built_fmus, build_config, name):
    n = build_config.tendon_nodes
    with Slave(built_fmus[name], name) as s:
        s.initialize(0.0, dict(initial_top_offset=2.0), inputs=dict(hinge_fx=T))
        drive(s, n, 10)
        st = s.get_state()
        first = drive(s, n, 20, k0=10)
        s.set_state(st)
        again = drive(s, n, 20, k0=10)
        assert np.array_equal(first, again)
        s.free_state(st)


def test_beam_fmu_matches_physics(built_fmus, build_config):
    n = build_config.tendon_nodes
    props = TendonProperties(n_segments=n)
    ref = BeamTendon(props, T)
    ref.set_state(ref.static_shape(2.0, T), top_force=(T, 0.0))
    with Slave(built_fmus["beam"], "beam") as s:
        s.initialize(0.0, dict(initial_top_offset=2.0), inputs=dict(hinge_fx=T))
        rows = drive(s, n, 30)
    for k in range(30):
        ref.advance(0.05, (T, 1e5 * np.sin(0.3 * k)), NodeKinematics(np.full(n, 0.5), np.zeros(n), np.zeros(n), np.zeros(n)))
    np.testing.assert_allclose(rows[-1][:4], np.concatenate([ref.top_position, ref.top_velocity]), rtol=1e-13, atol=1e-13)


def test_spring_fmu_matches_physics(built_fmus, build_config):
    n = build_config.tendon_nodes
    with Slave(built_fmus["spring"], "spring") as s:
        s.initialize(0.0, dict(initial_top_offset=0.0), inputs=dict(hinge_fx=T))
        rows = drive(s, n, 5)
    ref = SpringTendon(470.0, n_nodes=n, top_tension=T)
    for k in range(5):
        ref.advance(0.05, (T, 1e5 * np.sin(0.3 * k)))
    np.testing.assert_allclose(rows[-1][:4], np.concatenate([ref.top_position, ref.top_velocity]), rtol=1e-14)


@pytest.mark.parametrize("name", ["beam", "spring"])
def test_slack_discards_step_with_time_and_place(built_fmus, build_config, name):
    with Slave(built_fmus[name], name) as s:
        s.initialize(0.0, inputs=dict(hinge_fx=T))
        s.do_step(0.0, 0.05)
        s.set(dict(hinge_fx=-2.0e6))
        with pytest.raises(FmuError) as err:
            s.do_step(0.05, 0.05)
        msg = str(err.value)
        assert err.value.status == "DISCARD"
        assert "slack" in msg and "t = 0.05 s" in msg and ("height" in msg or "top" in msg)


def test_beam_bad_parameter_refused(built_fmus):
    s = Slave(built_fmus["beam"], "beam_bad")
    try:
        with pytest.raises(FmuError, match=r"parameter inner_diameter = 0.7 m is out of range"):
            s.initialize(0.0, dict(inner_diameter=0.7))
    finally:
        s.close()


def test_all_fmus_and_two_tendon_instances_in_one_process(built_fmus, build_config):
    n = build_config.tendon_nodes
    slaves = [Slave(built_fmus[k], f"{k}{i}") for k in ("waves", "beam", "spring") for i in (1, 2)]
    try:
        for s in slaves:
            s.initialize(0.0, inputs=dict(hinge_fx=T) if s.has("hinge_fx") else None)
        b1, b2 = slaves[2], slaves[3]
        r1 = drive(b1, n, 5, fy=lambda k: 1e5)
        r2 = drive(b2, n, 5, fy=lambda k: -1e5)
        assert r1[-1][1] > 0 > r2[-1][1]  # each instance has its own state
        for s in slaves:
            s.do_step(0.0, 0.05) if s.has("eta") else None
    finally:
        for s in slaves:
            s.close()


@pytest.mark.parametrize("name", ["beam", "spring"])
def test_an_initial_top_offset_out_of_range_is_refused_naming_it(built_fmus, name):
    """10^6 m ran with status OK before; the FMU now refuses it at initialisation, as the scenario's
    run.initial_offset is refused beyond the same bound."""
    from fmus.tendon.properties import MAX_INITIAL_TOP_OFFSET
    with Slave(built_fmus[name], name) as s:
        with pytest.raises(FmuError, match="initial_top_offset"):
            s.initialize(0.0, dict(initial_top_offset=1e6), inputs=dict(hinge_fx=T))
    with Slave(built_fmus[name], name) as s:
        s.initialize(0.0, dict(initial_top_offset=MAX_INITIAL_TOP_OFFSET), inputs=dict(hinge_fx=T))
