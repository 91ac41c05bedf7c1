"""The FMUs refuse what the FMI 2.0 standard does not allow, driven through plain fmpy as another tool
would, and their serialised states cannot run code (fmus/common/fmi_adapter.py, state_codec.py).

pythonfmu 0.7 can answer a call with fmi2Discard (a step that returns False) or fmi2Fatal (any
Python exception), never fmi2Error: refused steps are fmi2Discard, every other refusal fmi2Fatal
(docs/reliability.md). Each comes with a log message that says what was refused and why.
"""
import ctypes
import gc
import json
import math
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE)
from fmpy.fmi1 import FMICallException

from fmus.common import state_codec

pytestmark = pytest.mark.xdist_group("fmi_state_machine")
libc = ctypes.CDLL(None)
calloc, free = libc.calloc, libc.free
calloc.restype, calloc.argtypes = ctypes.c_void_p, [ctypes.c_size_t, ctypes.c_size_t]
free.argtypes = [ctypes.c_void_p]


class Fmu:
    """One instance through fmpy's FMU2Slave, its log messages collected."""

    def __init__(self, path: Path, unzip: str):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}
        self.log = []
        self.f = FMU2Slave(guid=self.md.guid, unzipDirectory=unzip,
                           modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="probe")
        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: self.log.append(msg.decode()))
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._cb = cb
        self.f.instantiate(callbacks=cb, loggingOn=True)

    def start(self):
        self.f.setupExperiment(startTime=0.0)
        self.f.enterInitializationMode()
        self.f.exitInitializationMode()
        return self

    def status(self, call, *args) -> str:
        """'ok', or the status an FMICallException reports ('discard', 'fatal', ...)."""
        try:
            call(*args)
            return "ok"
        except FMICallException as exc:
            return str(exc).rsplit("(", 1)[-1].rstrip(").")

    def outputs(self, n=8):
        """The first ``n`` Real outputs but the wall clock."""
        vrs = [v.valueReference for v in self.md.modelVariables if v.causality == "output" and v.type == "Real"
               and v.name != "physics_wall_time"][:n]
        return self.f.getReal(vrs)

    def close(self):
        self.f.freeInstance()


@pytest.fixture(scope="module")
def fmus(built_fmus):
    return {k: (p, extract(str(p))) for k, p in built_fmus.items()}


@pytest.fixture(params=["hull", "beam", "waves"])
def fmu(request, fmus):
    path, unzip = fmus[request.param]
    f = Fmu(path, unzip)
    yield f
    f.close()


def test_steps_that_are_not_finite_and_positive_are_discarded_and_leave_the_state(fmu):
    fmu.start()
    assert fmu.status(fmu.f.doStep, 0.0, 0.05) == "ok"
    before = fmu.outputs()
    for h, why in ((-0.05, "the step must be > 0"), (0.0, "the step must be > 0"),
                   (math.nan, "must be finite"), (math.inf, "must be finite")):
        assert fmu.status(fmu.f.doStep, 0.05, h) == "discard"
        assert why in fmu.log[-1]
        assert fmu.outputs() == before          # nothing was integrated, backwards or otherwise
    assert fmu.status(fmu.f.doStep, 0.05, 0.05) == "ok"


def test_a_step_too_long_or_a_time_that_jumps_is_discarded_and_leaves_the_state(fmu):
    """doStep(0, 1e6) would run for hours in one call; a current time 100 s ahead or back at 0 is not
    where the last step ended. Each is fmi2Discard with a message, and nothing is integrated."""
    fmu.start()
    assert fmu.status(fmu.f.doStep, 0.0, 1e6) == "discard" and "at most 100 s" in fmu.log[-1]
    assert fmu.status(fmu.f.doStep, 0.0, 0.05) == "ok"
    before = fmu.outputs()
    for t in (100.05, 0.0, 0.05 + 1e-3):
        assert fmu.status(fmu.f.doStep, t, 0.05) == "discard", t
        assert "the last step ended at t = 0.05 s" in fmu.log[-1] and "may not jump" in fmu.log[-1]
        assert fmu.outputs() == before
    assert fmu.status(fmu.f.doStep, 0.05, 0.05) == "ok"
    assert fmu.status(fmu.f.doStep, 0.1 + 1e-13, 0.05) == "ok"     # a master's rounding is not a jump


def test_an_invalid_value_reference_or_an_output_set_is_named(fmu):
    fmu.start()
    assert fmu.status(fmu.f.getReal, [99999]) == "fatal"
    assert any("value reference 99999 is not a variable" in m for m in fmu.log[-2:]), fmu.log[-2:]
    out = next(v for v in fmu.md.modelVariables if v.causality == "output" and v.type == "Real")
    assert fmu.status(fmu.f.setReal, [out.valueReference], [1.0]) == "fatal"
    said = f"{out.name} (value reference {out.valueReference}) is an output: it cannot be set"
    assert any(said in m for m in fmu.log[-2:]), fmu.log[-2:]


def test_calls_in_the_wrong_state_are_refused(fmu):
    assert fmu.status(fmu.f.doStep, 0.0, 0.05) == "discard"
    assert "doStep in instantiated" in fmu.log[-1]
    assert fmu.status(fmu.f.exitInitializationMode) == "fatal"
    assert "exit_initialization_mode is not allowed in instantiated" in " ".join(fmu.log)


def test_nothing_is_stepped_or_set_after_terminate(fmu):
    fmu.start()
    fmu.f.doStep(0.0, 0.05)
    fmu.f.terminate()
    assert fmu.status(fmu.f.doStep, 0.05, 0.05) == "discard" and "doStep in terminated" in fmu.log[-1]
    inp = next(v for v in fmu.md.modelVariables if v.causality == "input" and v.type == "Real")
    assert fmu.status(fmu.f.setReal, [inp.valueReference], [1.0]) == "fatal"
    assert "not allowed in terminated" in " ".join(fmu.log)


def test_a_fixed_parameter_set_after_initialisation_is_refused_and_keeps_its_value(fmu):
    fmu.start()
    vr = fmu.vr["hold_inputs_until"]
    old = fmu.f.getReal([vr])
    assert fmu.status(fmu.f.setReal, [vr], [7.0]) == "fatal"
    assert "hold_inputs_until is a fixed parameter" in " ".join(fmu.log)
    assert fmu.f.getReal([vr]) == old           # what getReal shows is what the physics uses


def test_non_finite_inputs_are_refused_at_the_next_step(fmu):
    fmu.start()
    name = "station[3].y" if "station[3].y" in fmu.vr else "hinge_fy"
    before = fmu.outputs()
    fmu.f.setReal([fmu.vr[name]], [math.nan])
    assert fmu.status(fmu.f.doStep, 0.0, 0.05) == "discard"
    assert f"input {name} = nan is not finite" in fmu.log[-1]
    assert all(math.isfinite(v) for v in fmu.outputs()) and fmu.outputs() == before
    fmu.f.setReal([fmu.vr[name]], [0.0])        # a finite value again: stepping goes on
    assert fmu.status(fmu.f.doStep, 0.0, 0.05) == "ok"


def _package(built_fmus) -> str:
    return json.loads((built_fmus["hull"].parent / "build-info.json").read_text())["package"]


@pytest.mark.parametrize("kind", ["hull", "beam", "spring", "waves"])
def test_a_serialised_state_restores_the_same_future(kind, fmus):
    f = Fmu(*fmus[kind]).start()
    try:
        f.f.doStep(0.0, 0.05)
        blob = f.f.serializeFMUstate(f.f.getFMUstate())
        assert bytes(blob[:8]) == b"TLPSTATE"
        f.f.doStep(0.05, 0.05)
        want = f.outputs(40)
        f.f.setFMUstate(f.f.deSerializeFMUstate(blob))
        f.f.doStep(0.05, 0.05)
        assert f.outputs(40) == want            # bit for bit
    finally:
        f.close()


# the explicit exchange's modes keep their inputs' last sample (extrapolate_inputs): part of the state
EXTRAPOLATING = {"hull": ({"lateral_force_input": True, "extrapolate_inputs": True}, "hinge_fy", 1e5),
                 "beam": ({"top_motion_input": True, "extrapolate_inputs": True}, "hinge_vy_end", 0.01),
                 "spring": ({"top_motion_input": True, "extrapolate_inputs": True}, "hinge_vy_end", 0.01),
                 "waves": ({"extrapolate_inputs": True}, "station[1].y", 1.0)}


@pytest.mark.parametrize("kind", list(EXTRAPOLATING))
def test_a_serialised_state_keeps_the_inputs_history_the_extrapolation_needs(kind, fmus):
    """Inputs that change every step, carried across each step from their last two samples: a state saved
    after two steps and restored after a third gives the third step's outputs again, bit for bit (the
    last sample restored with it), which differ from those of the inputs held."""
    switches, name, size = EXTRAPOLATING[kind]
    f = Fmu(*fmus[kind])
    try:
        f.f.setBoolean([f.vr[k] for k in switches], list(switches.values()))
        f.start()
        for k in range(2):
            f.f.setReal([f.vr[name]], [size * (k + 1)])
            f.f.doStep(0.05 * k, 0.05)
        blob = f.f.serializeFMUstate(f.f.getFMUstate())
        f.f.setReal([f.vr[name]], [size * 3.5])
        f.f.doStep(0.1, 0.05)
        want = f.outputs(40)
        f.f.setFMUstate(f.f.deSerializeFMUstate(blob))
        f.f.setReal([f.vr[name]], [size * 3.5])
        f.f.doStep(0.1, 0.05)
        assert f.outputs(40) == want
        plain = Fmu(*fmus[kind])     # the same three steps, inputs held: another result
        try:
            plain.f.setBoolean([plain.vr[k] for k in switches], [v if k != "extrapolate_inputs" else False
                                                                 for k, v in switches.items()])
            plain.start()
            for k, u in enumerate((1.0, 2.0, 3.5)):
                plain.f.setReal([plain.vr[name]], [size * u])
                plain.f.doStep(0.05 * k, 0.05)
            assert plain.outputs(40) != want
        finally:
            plain.close()
    finally:
        f.close()


def test_crafted_other_and_altered_states_are_refused_and_run_nothing(fmus, built_fmus, tmp_path):
    import os
    import pickle
    marker = tmp_path / "pwned"

    class Evil:
        def __reduce__(self):
            return (os.system, (f"touch {marker}",))

    hull = Fmu(*fmus["hull"]).start()
    tendon = Fmu(*fmus["beam"]).start()
    try:
        hull_blob = bytes(hull.f.serializeFMUstate(hull.f.getFMUstate()))
        tendon_blob = bytes(tendon.f.serializeFMUstate(tendon.f.getFMUstate()))
        altered = bytearray(tendon_blob)
        altered[len(altered) // 2] ^= 0x01
        pkg = _package(built_fmus)
        state = state_codec.decode(tendon_blob, "TlpTendonBeam", pkg)
        other_version = state_codec.encode(state, "TlpTendonBeam", "tlp_fmus_000000000000")
        state["model"]["v"] = state["model"]["v"][:-3]       # a tendon of fewer nodes
        other_size = state_codec.encode(state, "TlpTendonBeam", pkg)
        cases = [(pickle.dumps(Evil()), "not a tlp-cosim FMU state"),
                 (hull_blob, "a state of 'TlpHull', not of 'TlpTendonBeam'"),
                 (bytes(altered), "checksum does not match"),
                 (tendon_blob[:-100], "checksum does not match"),
                 (other_version, "code version 'tlp_fmus_000000000000'"),
                 (other_size, "another size or layout")]
        for blob, why in cases:
            n = len(tendon.log)
            assert tendon.status(tendon.f.setFMUstate, tendon.f.deSerializeFMUstate(blob)) == "fatal"
            assert any(why in m for m in tendon.log[n:]), (why, tendon.log[n:])
        assert not marker.exists()
    finally:
        hull.close()
        tendon.close()


@pytest.mark.parametrize("kind,n", [("hull", 10_000), ("beam", 1_500), ("waves", 1_500)])
def test_mutated_states_with_a_recomputed_checksum_are_refused_with_a_reason_and_never_crash(kind, n, built_fmus):
    """10 000 mutated blobs into the hull (fewer into the larger states), in a child process through plain
    fmpy: bytes flipped or cut, and, most of them, the JSON tree changed with its checksum computed
    again (tests/state_fuzz.py). No crash (a crafted float once segfaulted the importer after five
    refusals), no hang, every refusal logged with its reason, nothing accepted but a number changed
    into another number or a part that a fresh instance has as None (a history) made None, and the
    good state still restores the same future."""
    out = subprocess.run([sys.executable, str(Path(__file__).with_name("state_fuzz.py")), str(built_fmus[kind]),
                          str(n), "7"], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    d = json.loads(out.stdout.strip().splitlines()[-1])
    assert sum(d["status"].values()) == n and set(d["status"]) <= {"ok", "fatal"}, d["status"]
    assert d["n_silent"] == 0, d["silent"]
    assert d["same_future"]
    assert d["status"]["fatal"] >= 0.9 * n
    from fmus.common.fmi_adapter import TlpSlave
    odd = [c for changed in d["accepted_changes"] for c in changed if not (
        c.endswith(": number") or (c.endswith(": none") and c[:-6].rsplit(".", 1)[-1] in TlpSlave.nullable_state_parts))]
    assert not odd, odd
    # the mutations reach the parser's own checks, not only the checksum
    assert len(d["reasons"]) >= 10, d["reasons"]


@pytest.mark.parametrize("via", ["memory", "bytes"])
def test_a_state_of_an_instance_with_other_parameters_is_refused_naming_the_parameter(via, fmus):
    a, b = Fmu(*fmus["hull"]), Fmu(*fmus["hull"])
    try:
        b.f.setReal([b.vr["initial_surge"]], [3.0])
        a.start(), b.start()
        a.f.doStep(0.0, 0.05)
        state = a.f.getFMUstate()
        if via == "bytes":
            state = b.f.deSerializeFMUstate(a.f.serializeFMUstate(state))
        before = b.outputs()
        assert b.status(b.f.setFMUstate, state) == "fatal"
        assert any("other parameters: initial_surge = 0.0 in the state, 3.0 here" in m for m in b.log), b.log[-3:]
        assert b.outputs() == before
        # an instance set up alike takes it
        c = Fmu(*fmus["hull"]).start()
        assert c.status(c.f.setFMUstate, c.f.deSerializeFMUstate(a.f.serializeFMUstate(a.f.getFMUstate()))) == "ok"
        c.close()
    finally:
        a.close()
        b.close()


def test_the_parts_of_a_state_that_may_be_none_are_those_of_a_fresh_instance():
    """A restored state may hold None only where a fresh instance's state does (a history not yet
    started): anywhere else a None would pass the layout check and break the instance."""
    from fmus.common.fmi_adapter import TlpSlave
    from fmus.hull.tlp_hull_fmu import TlpHull
    from fmus.tendon.tlp_tendon_beam_fmu import TlpTendonBeam
    from fmus.tendon.tlp_tendon_spring_fmu import TlpTendonSpring
    from fmus.waves.tlp_waves_fmu import TlpWaves

    def nones(x, key=""):
        if x is None:
            yield key
        elif isinstance(x, dict):
            for k, v in x.items():
                yield from nones(v, k)
        elif isinstance(x, (list, tuple)):
            for v in x:
                yield from nones(v, key)
        elif hasattr(x, "__dataclass_fields__"):
            for k in x.__dataclass_fields__:
                yield from nones(getattr(x, k), k)

    found = set()
    for cls in (TlpWaves, TlpHull, TlpTendonBeam, TlpTendonSpring):
        s = cls(instance_name="fresh")
        s.setup_experiment(0.0, None, None)
        s.enter_initialization_mode()
        s.exit_initialization_mode()
        found |= set(nones(type(s)._get_fmu_state.__wrapped__(s)))
    assert found == set(TlpSlave.nullable_state_parts)


def test_a_refusal_leaves_the_reference_counts_as_they_were(fmus):
    """pythonfmu releases the instance and its log queue once more than it took when it turns an
    exception into fmi2Fatal; the adapter takes that reference back (docs/reliability.md)."""
    gc.collect()
    f = Fmu(*fmus["hull"]).start()
    slaves = [o for o in gc.get_objects() if type(o).__name__ == "TlpHull" and getattr(o, "_fmi_state", "") ==
              "step mode"]
    assert len(slaves) == 1
    s = slaves[0]
    before = (sys.getrefcount(s), sys.getrefcount(s.log_queue), sys.getrefcount(type(s)))
    assert f.status(f.f.setReal, [f.vr["hold_inputs_until"]], [1.0]) == "fatal"
    assert (sys.getrefcount(s), sys.getrefcount(s.log_queue), sys.getrefcount(type(s))) == before
    del s, slaves
    f.close()


_CHILD = """
import sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
path = sys.argv[1]
md = read_model_description(path)
f = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
              instanceName="h")
f.instantiate()
f.setupExperiment(startTime=0.0)
f.enterInitializationMode()
f.exitInitializationMode()
for i in range(40):
    f.doStep(i * 0.05, 0.05)
if sys.argv[2] == "refused":
    try:
        f.setReal([0], [1.0])
    except Exception:
        pass
f.terminate()
f.freeInstance()
print("clean", flush=True)
import os
os._exit(0)     # the documented end of a Python importer: no teardown of the native libraries
"""


@pytest.mark.slow
@pytest.mark.parametrize("after", ["steps", "refused"])
def test_the_documented_call_order_exits_cleanly(after, built_fmus):
    """Stepped, terminated, freed, then ``os._exit`` (docs/fmi-notes.md, the FMUs' documentation), with
    and without a refused call before: the process exits cleanly every time. Without ``os._exit`` the
    interpreter's teardown aborted 7 to 14 runs in 30 on this machine (docs/reliability.md)."""
    for _ in range(4):
        r = subprocess.run([sys.executable, "-c", _CHILD, str(built_fmus["hull"]), after], capture_output=True,
                           text=True, timeout=120)
        assert r.returncode == 0 and r.stdout.strip().endswith("clean"), r.stderr[-2000:]


def test_fmu_files_that_are_not_fmus_are_named(tmp_path, built_fmus):
    from orchestrator.app.runner import FmuFileError, check_fmu_files
    good = built_fmus["hull"].read_bytes()
    (tmp_path / "trunc.fmu").write_bytes(good[: len(good) // 3])
    (tmp_path / "text.fmu").write_text("not a zip")
    with zipfile.ZipFile(built_fmus["hull"]) as zin, zipfile.ZipFile(tmp_path / "badxml.fmu", "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            zout.writestr(item, b"<fmiModelDescription" if item.filename == "modelDescription.xml" else data)
    for name, why in (("trunc", "not an FMU"), ("text", "not an FMU"), ("badxml", "not a valid FMU")):
        with pytest.raises(FmuFileError, match=f"{name}.fmu: {why}"):
            check_fmu_files({"hull": tmp_path / f"{name}.fmu"})
