"""What every FMU adapter of this project shares, over ``pythonfmu.Fmi2Slave``.

This is the only module under ``fmus`` (with the ``tlp_*_fmu.py`` scripts)
that knows FMI. It adds what pythonfmu 0.7 lacks and the project needs:

- units on Real variables (written to ``modelDescription.xml`` with a
  ``UnitDefinitions`` section, so importers can check connections);
- array-like variables ``name[i].field`` backed by one numpy array, so the
  physics sees arrays while FMI sees scalars;
- outputs declared ``initial=exact`` (``fmpy validate`` needs it);
- model errors turned into an FMI log message carrying the physics' own
  text before the status goes to the importer;
- the FMI 2.0 state machine: calls in the wrong state, a step that is not
  finite and positive, non-finite inputs and fixed parameters set after
  initialisation are refused with a log message (:class:`FmiCallRefused`);
- FMU states serialised without pickle (``fmus/common/state_codec.py``).

What pythonfmu 0.7 can and cannot return: ``do_step`` returning False is
fmi2Discard; any Python exception is fmi2Fatal (there is no path to
fmi2Error). Refused steps are therefore fmi2Discard, every other refusal
fmi2Fatal. pythonfmu also releases its references to the instance, its
class and its log queue when it turns an exception into fmi2Fatal, and
again in ``fmi2FreeInstance``: one release too many, which freed the log
queue under the living instance and aborted the importer later ("corrupted
double-linked list"). :func:`_survive_fatal` adds the reference it takes.
"""
from __future__ import annotations

import ctypes
import functools
import math
import traceback

import numpy as np
from pythonfmu import (Boolean, DefaultExperiment, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer,
                       Real, String)
from pythonfmu.enums import Fmi2Status
from xml.etree.ElementTree import Element, SubElement

from fmus.common import state_codec
from fmus.common.checks import ModelAssumptionError, ParameterError
from fmus.common.hinge import StepCompliance
from fmus.common.units import BASE_UNITS

__all__ = ["TlpSlave", "FmiCallRefused"]

state_codec.register(StepCompliance)

# the FMI 2.0 co-simulation states an instance passes through
INSTANTIATED, INITIALISING, STEPPING, TERMINATED, FAILED = (
    "instantiated", "initialisation mode", "step mode", "terminated", "failed initialisation")
# the package this adapter is part of (tlp_fmus_<hash> inside an FMU): a serialised state of
# other code is refused
CODE_VERSION = __name__.split(".")[0]


MAX_COMMUNICATION_STEP = 100.0
"""The longest doStep an FMU takes [s]: a longer one is refused (fmi2Discard). Its bodies take internal
substeps of milliseconds, so one call of 10^6 s would run for hours; a master takes several steps
instead (the orchestrator's macro step is at most 1 s)."""


def _time_jumps(t_next, current_time: float, step_size: float) -> bool:
    """Whether a doStep at ``current_time`` is not where the last step ended (``t_next``; None: anywhere),
    beyond a master's rounding (1e-6 of the step plus 1e-9 of the time)."""
    return t_next is not None and abs(current_time - t_next) > 1e-6 * step_size + 1e-9 * abs(current_time)


PARAMETERS_KEY = "_parameters"
"""The entry of every FMU state that holds the instance's parameter values (checked on restore)."""


class FmiCallRefused(RuntimeError):
    """An FMI call the standard does not allow here; logged, then fmi2Fatal (pythonfmu 0.7)."""


class _RefusedState:
    """What a refused ``fmi2DeSerializeFMUstate`` gives (pythonfmu calls the decoder on the class, so
    it cannot fail the call without an instance to keep alive): restoring it is refused, with why."""

    def __init__(self, reason: str):
        self.reason = reason


class _Deserialized(dict):
    """A state read by ``fmi2DeSerializeFMUstate``: checked against this instance before it is set."""


def _same_value(a, b) -> bool:
    """Whether two parameter values are the same: equal numbers (an int start value and the float an
    importer set are one number; NaN is NaN), or equal of one type (True is not 1)."""
    if isinstance(a, bool) or isinstance(b, bool) or not (isinstance(a, (int, float)) and isinstance(b, (int, float))):
        return type(a) is type(b) and a == b
    return a == b or (a != a and b != b)


def _survive_fatal(slave) -> None:
    """Take the references pythonfmu 0.7 releases when it turns an exception into fmi2Fatal
    (``PySlaveInstance::handle_py_exception`` -> ``cleanPyObject``), which it releases again in
    ``fmi2FreeInstance``: the instance, its class and its log queue stay alive until the importer
    frees the instance, and are freed once then."""
    for obj in (slave, type(slave), slave.log_queue):
        ctypes.pythonapi.Py_IncRef(ctypes.py_object(obj))


# the calls pythonfmu makes on an instance, with the states each is allowed in (None: any)
_ALLOWED = {
    "setup_experiment": (INSTANTIATED,),
    "enter_initialization_mode": (INSTANTIATED,),
    "exit_initialization_mode": (INITIALISING,),
    "terminate": (STEPPING, FAILED),
    "do_step": (STEPPING,),
    "_get_fmu_state": (INITIALISING, STEPPING, TERMINATED),
    "_set_fmu_state": (INITIALISING, STEPPING, TERMINATED),
    "set_real": (INSTANTIATED, INITIALISING, STEPPING),
    "set_integer": (INSTANTIATED, INITIALISING, STEPPING),
    "set_boolean": (INSTANTIATED, INITIALISING, STEPPING),
    "set_string": (INSTANTIATED, INITIALISING, STEPPING),
    "get_real": None, "get_integer": None, "get_boolean": None, "get_string": None,
}
_NEXT = {"enter_initialization_mode": INITIALISING, "exit_initialization_mode": STEPPING, "terminate": TERMINATED}


def _on_fatal(self, name: str, exc: BaseException) -> None:
    """An exception is about to reach pythonfmu (fmi2Fatal): say what it is, then survive it."""
    if not getattr(exc, "_tlp_logged", False):
        self.log(f"{self.instance_name}: {name}: {exc}" if isinstance(exc, (FmiCallRefused, ParameterError))
                 else f"{self.instance_name}: {name}: internal error {exc!r} {_where(exc)}", Fmi2Status.error)
    _survive_fatal(self)


def _guard(name: str, fn):
    """``fn`` as an FMI call: checked against the state machine, its state transition made, and an
    exception that reaches pythonfmu logged first and survivable. The calls of every coupling
    iteration (step, set, get, state) have wrappers of their own, kept lean (benchmarks/bench_fmi_guard.py)."""
    allowed = _ALLOWED[name]

    if name == "do_step":
        def call(self, current_time, step_size):
            if self._fmi_state is not STEPPING:
                return self._refuse_step(f"doStep in {self._fmi_state}")
            if self._nonfinite or not (0.0 < step_size <= MAX_COMMUNICATION_STEP and math.isfinite(current_time)) \
                    or _time_jumps(self._t_next, current_time, step_size):
                return self._refuse_step(self._step_refusal(current_time, step_size))
            try:
                done = fn(self, current_time, step_size)
            except BaseException as exc:
                _on_fatal(self, name, exc)
                raise
            if done is not False:
                self._t_next = current_time + step_size
            return done
    elif name.startswith("set_") and name != "setup_experiment":
        def call(self, vrs, values):
            try:
                if self._fmi_state is not INSTANTIATED:
                    if self._fmi_state not in allowed:
                        raise FmiCallRefused(f"setting variables is not allowed in {self._fmi_state} "
                                             "(FMI 2.0 state machine)")
                    self._check_set(vrs)
                return fn(self, vrs, values)
            except BaseException as exc:
                _on_fatal(self, name, exc)
                raise
    elif name in ("_set_fmu_state", "_get_fmu_state"):
        restoring = name == "_set_fmu_state"

        def call(self, *args):
            if self._in_state_call:         # a subclass's state calling its base class's: checked once
                return fn(self, *args)
            self._in_state_call = True
            try:
                if self._fmi_state not in allowed:
                    raise FmiCallRefused(f"{name} is not allowed in {self._fmi_state} (FMI 2.0 state machine)")
                if not restoring:
                    out = fn(self)
                    if type(out) is dict:
                        out[PARAMETERS_KEY] = self._parameter_record()
                    return out
                body, backup = self._check_restorable(args[0])
                try:
                    fn(self, body)
                except Exception as exc:
                    if backup is None:
                        raise
                    fn(self, backup)       # a blob's state that does not fit: the instance keeps its own
                    raise FmiCallRefused(f"setFMUstate: refused a malformed state ({type(exc).__name__}: "
                                         f"{str(exc)[:200]}); the instance keeps its state") from None
                self._t_next = None        # the restored state's own time: the next step says it
                return None
            except BaseException as exc:
                _on_fatal(self, name, exc)
                raise
            finally:
                self._in_state_call = False
    elif allowed is None:
        def call(self, vrs):
            try:
                return fn(self, vrs)
            except BaseException as exc:
                _on_fatal(self, name, exc)
                raise
    else:
        after = _NEXT.get(name)

        def call(self, *args):
            try:
                if self._fmi_state not in allowed:
                    raise FmiCallRefused(f"{name} is not allowed in {self._fmi_state} (FMI 2.0 state machine)")
                if after is None:
                    return fn(self, *args)
                try:
                    out = fn(self, *args)
                except BaseException:
                    if after is STEPPING:
                        self._fmi_state = FAILED
                    raise
                self._fmi_state = after
                return out
            except BaseException as exc:
                _on_fatal(self, name, exc)
                raise

    functools.update_wrapper(call, fn)
    call._tlp_guarded = True
    return call


def _guard_class(cls) -> None:
    for name in _ALLOWED:
        fn = cls.__dict__.get(name)
        if fn is not None and not getattr(fn, "_tlp_guarded", False):
            setattr(cls, name, _guard(name, fn))

_MAX_LOG = 800


def _where(exc: BaseException) -> str:
    """The innermost frame of an exception, as 'at file:line in function' (a traceback is too long)."""
    tb = traceback.extract_tb(exc.__traceback__)
    if not tb:
        return ""
    f = tb[-1]
    return f"at {f.filename.rsplit('/', 1)[-1]}:{f.lineno} in {f.name}"


DEFAULT_EXPERIMENT = DefaultExperiment(start_time=0.0, stop_time=60.0, step_size=0.05)
"""What a plain ``fmpy simulate`` (or any importer that reads DefaultExperiment) runs: one minute at the
project's default macro step of 0.05 s, instead of fmpy's 1 s."""


class TlpSlave(Fmi2Slave):
    """Base of the project's FMU slaves: declare variables with units, map arrays, report errors."""

    log_categories = dict(Fmi2Slave.log_categories)
    default_experiment = DEFAULT_EXPERIMENT
    nullable_state_parts = frozenset({"history", "coupling_history", "compliance", "top", "end_eval", "end_mass",
                                      "end_strips", "_positions_state"})
    """The parts of a state that are None in a fresh instance (nothing recorded yet): a restored state may
    hold None there, nowhere else (tests/test_fmi_state_machine.py checks the list against each FMU)."""

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        _guard_class(cls)

    def __init__(self, **kwargs):
        self._fmi_state = INSTANTIATED
        self._nonfinite: dict[int, float] = {}     # inputs set to NaN or inf, refused at the next step
        self._fixed_vrs: frozenset | None = None
        self._t_next: float | None = None          # where the next doStep must start (None: anywhere)
        self._in_state_call = False
        self._state_parts_seen: dict = {}          # the layout of each nullable state part, once shown
        super().__init__(**kwargs)
        self._units: dict[str, str] = {}
        self._bounds: dict[str, tuple] = {}         # name -> (min, max) written to the model description
        # value reference -> (attribute, index or None for a scalar attribute)
        self._slots: dict[int, tuple[str, int | None]] = {}
        self._settable: set[int] = set()
        self._plans: dict[tuple, list] = {}
        # lazy outputs: attribute -> the function that computes its group, and the stale groups
        self._group_of: dict[str, object] = {}
        self._all_groups: frozenset = frozenset()
        self._stale: set = set()

    # ------------------------------------------------------------- declarations
    def _register_real(self, name, causality, unit, description, getter=None, setter=None,
                       variability=None):
        initial = Fmi2Initial.exact if causality == Fmi2Causality.output else None
        if causality == Fmi2Causality.parameter:
            variability = variability or Fmi2Variability.fixed
        kw = dict(causality=causality, description=description, getter=getter, setter=setter)
        if initial is not None:
            kw["initial"] = initial
        if variability is not None:
            kw["variability"] = variability
        self.register_variable(Real(name, **kw))
        if getter is None:  # a plain attribute: served by the fast path too
            self._slots[len(self.vars) - 1] = (name, None)
            if causality != Fmi2Causality.output:
                self._settable.add(len(self.vars) - 1)
        if unit:
            self._units[name] = unit

    def parameter(self, name, value, unit, description, kind=float, lo=None, hi=None):
        """A fixed parameter stored as attribute ``name``; kind float, int, bool or str. Numeric ``lo`` and
        ``hi`` become the variable's ``min`` and ``max`` (inclusive in FMI: an open bound is still
        refused by the model's own check)."""
        setattr(self, name, value)
        if kind in (int, float) and (isinstance(lo, (int, float)) or isinstance(hi, (int, float))):
            self._bounds[name] = (lo if isinstance(lo, (int, float)) else None,
                                  hi if isinstance(hi, (int, float)) else None)
        if kind is bool:
            self.register_variable(Boolean(name, causality=Fmi2Causality.parameter,
                                           variability=Fmi2Variability.fixed, description=description))
        elif kind is float:
            self._register_real(name, Fmi2Causality.parameter, unit, description)
        elif kind is int:
            self.register_variable(Integer(name, causality=Fmi2Causality.parameter,
                                           variability=Fmi2Variability.fixed, description=description))
        else:
            self.register_variable(String(name, causality=Fmi2Causality.parameter,
                                          variability=Fmi2Variability.fixed, description=description))

    def scalar(self, name, causality, value, unit, description):
        """A Real input or output stored as attribute ``name``."""
        setattr(self, name, value)
        self._register_real(name, causality, unit, description)

    def scalar_view(self, name, causality, attr, index, unit, description):
        """A Real output ``name`` that is element ``index`` of the numpy array ``self.<attr>`` (outputs
        that change together are published as one array, not one attribute each)."""
        getter = (lambda: float(getattr(self, attr)[index]))
        self._register_real(name, causality, unit, description, getter=getter)
        self._slots[len(self.vars) - 1] = (attr, index)

    def array(self, prefix, field, attr, causality, unit, description, start):
        """Scalars ``prefix[i].field`` (i from 1) backed by the numpy array ``self.<attr>``."""
        start = np.asarray(start, dtype=float)
        setattr(self, attr, start.copy())
        for i in range(start.size):
            getter = (lambda i=i: float(getattr(self, attr)[i]))
            setter = None
            if causality != Fmi2Causality.output:
                def setter(v, i=i):
                    getattr(self, attr)[i] = v
            self._register_real(f"{prefix}[{i + 1}].{field}", causality, unit,
                                f"{description} at {prefix} {i + 1}", getter=getter, setter=setter)
            self._slots[len(self.vars) - 1] = (attr, i)
            if causality != Fmi2Causality.output:
                self._settable.add(len(self.vars) - 1)

    # ------------------------------------------------------------- lazy outputs
    # A master reads a few outputs after each step and rolls back and steps again several times per
    # macro step: outputs are computed when one of their group is read, once per step, never on
    # setFMUstate.
    def lazy_outputs(self, fn, attrs):
        """The output attributes ``attrs`` are computed by ``fn()`` when one of them is read after a step."""
        for a in attrs:
            self._group_of[a] = fn
        self._stale.add(fn)
        self._all_groups = frozenset(self._group_of.values())

    def outputs_changed(self):
        """The model's state changed (a step, a restored state): every lazy group is stale."""
        self._stale = set(self._all_groups)

    def _refresh(self, groups=None):
        if getattr(self, "model", None) is None or not self._stale:
            return
        for g in (list(self._stale) if groups is None else groups):
            if g in self._stale:
                self._stale.discard(g)
                g()

    # ------------------------------------------------------------- fast value access
    # pythonfmu calls one Python getter per variable; a master reading a few
    # hundred node outputs each step would spend more time there than in the
    # physics. Requests that touch only array variables are served by numpy
    # fancy indexing, with the plan cached per tuple of value references.
    def _plan(self, vrs, setting=False):
        key = (setting, tuple(vrs))
        plan = self._plans.get(key)
        if plan is None:
            allowed = self._settable if setting else self._slots
            if not all(vr in allowed for vr in key[1]):
                plan = False
            else:
                groups: dict[str, tuple[list, list]] = {}
                for pos, vr in enumerate(key[1]):
                    attr, i = self._slots[vr]
                    g = groups.setdefault(attr, ([], []))
                    g[0].append(pos)
                    g[1].append(i)
                plan = [(attr, np.array(p), None if ix[0] is None else np.array(ix))
                        for attr, (p, ix) in groups.items()]
                if not setting:
                    need = []
                    for attr in groups:
                        g = self._group_of.get(attr)
                        if g is not None and g not in need:
                            need.append(g)
                    plan = (plan, need)
            if len(self._plans) < 64:
                self._plans[key] = plan
        return plan

    def _unknown(self, vrs, setting: bool) -> None:
        """Name an invalid value reference, or an output set, instead of pythonfmu's KeyError/TypeError."""
        for vr in vrs:
            v = self.vars.get(vr)
            if v is None:
                raise FmiCallRefused(f"value reference {vr} is not a variable of {type(self).__name__} (its model "
                                     f"description lists 0 to {max(self.vars)})")
            if setting and v.causality not in (Fmi2Causality.input, Fmi2Causality.parameter):
                raise FmiCallRefused(f"{v.name} (value reference {vr}) is an {v.causality.name}: it cannot be set")

    def get_real(self, vrs):
        plan = self._plan(vrs)
        if not plan:
            self._unknown(vrs, False)
            self._refresh()
            return super().get_real(vrs)
        plan, need = plan
        if self._stale:
            self._refresh(need)
        out = np.empty(len(vrs))
        for attr, pos, ix in plan:
            out[pos] = getattr(self, attr) if ix is None else getattr(self, attr)[ix]
        return out.tolist()

    def set_real(self, vrs, values):
        vals = np.asarray(values, dtype=float)
        try:        # the sum of a few values is the quickest test that all are finite
            bad = not math.isfinite(math.fsum(values) if len(values) < 16 else float(vals.sum()))
        except OverflowError:
            bad = True
        if bad or self._nonfinite:
            for vr, v in zip(vrs, vals.tolist()):
                if math.isfinite(v):
                    self._nonfinite.pop(vr, None)
                else:
                    self._nonfinite[vr] = v
        plan = self._plan(vrs, setting=True)
        if not plan:
            self._unknown(vrs, True)
            return super().set_real(vrs, values)
        for attr, pos, ix in plan:
            if ix is None:
                setattr(self, attr, float(vals[pos[-1]]))
            else:
                getattr(self, attr)[ix] = vals[pos]

    def set_integer(self, vrs, values):
        return super().set_integer(vrs, values)

    def set_boolean(self, vrs, values):
        return super().set_boolean(vrs, values)

    def set_string(self, vrs, values):
        return super().set_string(vrs, values)

    def get_integer(self, vrs):
        return super().get_integer(vrs)

    def get_boolean(self, vrs):
        return super().get_boolean(vrs)

    def get_string(self, vrs):
        return super().get_string(vrs)

    # ------------------------------------------------------------- FMI state machine
    def terminate(self):
        pass

    def _check_set(self, vrs) -> None:
        """After initialisation the fixed parameters are fixed: setting one is refused (the physics
        was built from the old value; taking the new one silently would show a value not simulated)."""
        if self._fixed_vrs is None:
            self._fixed_vrs = frozenset(vr for vr, v in self.vars.items()
                                        if v.causality == Fmi2Causality.parameter
                                        and v.variability == Fmi2Variability.fixed)
        if self._fmi_state is STEPPING and not self._fixed_vrs.isdisjoint(vrs):
            vr = next(v for v in vrs if v in self._fixed_vrs)
            raise FmiCallRefused(f"{self.vars[vr].name} is a fixed parameter: it cannot be set after "
                                 "initialisation (set it before fmi2EnterInitializationMode)")

    def _step_refusal(self, current_time, step_size) -> str:
        """Why a step cannot be taken (FMI 2.0: the step size is positive; the inputs are numbers)."""
        if not (math.isfinite(current_time) and math.isfinite(step_size)):
            return f"doStep({current_time!r}, {step_size!r}): the time and the step must be finite"
        if step_size <= 0.0:
            return f"doStep at t = {current_time:g} s with a step of {step_size!r} s: the step must be > 0"
        if step_size > MAX_COMMUNICATION_STEP:
            return (f"doStep at t = {current_time:g} s with a step of {step_size:g} s: at most "
                    f"{MAX_COMMUNICATION_STEP:g} s per communication step (a longer one would run for hours in one "
                    f"call; take several)")
        if _time_jumps(self._t_next, current_time, step_size):
            return (f"doStep at t = {current_time!r} s, but the last step ended at t = {self._t_next!r} s: the "
                    f"communication time may not jump or go back (FMI 2.0: each step starts where the last ended; "
                    f"restore a saved state to go back)")
        if self._nonfinite:
            vr, v = next(iter(self._nonfinite.items()))
            return (f"input {self.vars[vr].name} = {v!r} is not finite"
                    + (f" (and {len(self._nonfinite) - 1} more)" if len(self._nonfinite) > 1 else ""))
        return ""

    def _refuse_step(self, why: str) -> bool:
        self.log(f"{self.instance_name}: step refused: {why}", Fmi2Status.error)
        return False

    # ------------------------------------------------------------- FMU state
    def _get_fmu_state(self):
        # the parameters are in the parameter record, checked and never set on restore: pythonfmu's
        # default state would set them all again from whatever a blob holds
        return {v.name: v.getter() for v in self.vars.values() if v.causality != Fmi2Causality.parameter}

    def _set_fmu_state(self, state):
        return super()._set_fmu_state(state)

    # ------------------------------------------------------------- FMU state bytes
    @classmethod
    def _fmu_state_to_bytes(cls, state) -> bytes:
        return state_codec.encode(state, cls.__name__, CODE_VERSION)

    @classmethod
    def _fmu_state_from_bytes(cls, data: bytes):
        # never raise: pythonfmu 0.7 turns an exception here into fmi2Fatal without an instance to
        # keep alive, and releases references it did not take (a crash after a few such calls)
        try:
            state = state_codec.decode(data, cls.__name__, CODE_VERSION)
        except state_codec.StateError as exc:
            return _RefusedState(str(exc))
        except BaseException as exc:  # noqa: BLE001 - a decoder fault is a refusal too, with its reason
            return _RefusedState(f"malformed state ({type(exc).__name__}: {str(exc)[:200]})")
        return _Deserialized(state) if isinstance(state, dict) else _RefusedState("not a state of this FMU")

    def _parameter_record(self) -> dict:
        """Every parameter's value, kept in each state: a state restored into an instance of other
        parameters (another mesh, another hull) would show values not simulated. Fixed once stepping."""
        record = self.__dict__.get("_parameters_fixed")
        if record is None:
            record = {v.name: v.getter() for v in self.vars.values() if v.causality == Fmi2Causality.parameter}
            if self._fmi_state is STEPPING:
                self._parameters_fixed = record
        return record

    def _check_restorable(self, state):
        """The state to restore, without its parameter record, and, for a deserialised one, this
        instance's own state to go back to if it does not fit; refused (with why) if deserialisation
        refused it, if its parameters are not this instance's, or if it is of another size or layout."""
        if isinstance(state, _RefusedState):
            raise FmiCallRefused(f"setFMUstate: refused a serialised state: {state.reason}")
        if not isinstance(state, dict) or not isinstance(state.get(PARAMETERS_KEY), dict):
            raise FmiCallRefused("setFMUstate: not a state of this FMU (no parameter record)")
        saved, mine = state[PARAMETERS_KEY], self._parameter_record()
        if saved is not mine:
            diff = sorted(k for k in set(saved) | set(mine) if not _same_value(saved.get(k, ...), mine.get(k, ...)))
            if diff:
                k = diff[0]
                raise FmiCallRefused(
                    f"setFMUstate: a state of an instance with other parameters: {k} = {saved.get(k)!r} in the "
                    f"state, {mine.get(k)!r} here" + (f" (and {len(diff) - 1} more)" if len(diff) > 1 else "")
                    + "; restore it into an instance set up alike")
        body = {k: v for k, v in state.items() if k != PARAMETERS_KEY}
        if not isinstance(state, _Deserialized) or getattr(self, "model", True) is None:
            return body, None       # the importer's own in-memory state, or a body not built yet
        own = type(self)._get_fmu_state.__wrapped__(self)
        why = state_codec.incompatibility(body, own, nullable=self.nullable_state_parts, seen=self._state_parts_seen)
        if why:
            raise FmiCallRefused(f"setFMUstate: a state of another size or layout: {why}")
        return body, own

    # ------------------------------------------------------------- timing
    def declare_timing(self):
        """The output ``physics_wall_time`` [s]: wall time spent in this instance's physics (its steps
        and its own sea), so that a master can tell it from the FMI and adapter overhead."""
        self.scalar("physics_wall_time", Fmi2Causality.output, 0.0, "s",
                    "Wall time spent in this instance's physics (steps and own sea) since instantiation")

    # ------------------------------------------------------------- input hold
    def declare_input_hold(self):
        """The ``hold_inputs_until`` parameter: steps that start before it use the inputs as they were
        at the end of initialisation, whatever the importer sets. For importers that feed every input a
        zero before the first step instead of the connected outputs (fmpy's SSP runner does):
        ``hold_inputs_until = H / 2`` makes the first step start from the consistent initial values."""
        self.parameter("hold_inputs_until", 0.0, "s",
                       "Steps starting before this time [s] ignore the inputs and keep their values at the "
                       "end of initialisation (for importers that zero the inputs before the first step)")
        self._input_snapshot = None

    def enter_initialization_mode(self):
        # outputs valid already in initialisation mode, for importers that exchange values then
        # (libcosim does): an adapter with a _build() runs it here too; what is wrong (a parameter
        # not yet set) is no error yet, exit_initialization_mode reports it
        build = getattr(self, "_build", None)
        if build is not None:
            try:
                build()
            except Exception:  # noqa: BLE001
                self.model = None

    def snapshot_inputs(self, **override):
        """Remember every input's value at the end of initialisation (``override``: attribute values to
        hold instead, where the model knows better than an importer's initialisation-mode exchange)."""
        attrs = {self._slots[vr][0] for vr, v in self.vars.items()
                 if v.causality == Fmi2Causality.input and vr in self._slots}
        self._input_snapshot = {a: np.array(override.get(a, getattr(self, a)), dtype=float, copy=True)
                                for a in attrs}

    def hold_inputs(self, current_time: float):
        """Restore the initial inputs for a step that starts before ``hold_inputs_until``."""
        snap = getattr(self, "_input_snapshot", None)
        if snap and current_time < self.hold_inputs_until - 1e-12:
            for a, v in snap.items():
                setattr(self, a, float(v) if v.ndim == 0 else v.copy())

    # ------------------------------------------------------------- errors
    def discard(self, exc: BaseException, where: str) -> bool:
        """Report an error raised during a step and return False (fmi2Discard).

        A Python exception must never leave ``do_step``: pythonfmu 0.7
        crashes the importer's process (a segmentation fault in its
        exception handler) instead of returning fmi2Fatal. Broken model
        assumptions are the user's to act on and come with their message;
        anything else is a bug and comes with its traceback.
        """
        if isinstance(exc, (ParameterError, ModelAssumptionError)):
            msg = f"{self.instance_name}: {exc}"
        else:
            msg = f"{self.instance_name}: {where}: internal error {exc!r} {_where(exc)}"
        self.log(msg, Fmi2Status.error)
        return False

    def log(self, msg, status=Fmi2Status.ok, category=None, debug=None):
        """As pythonfmu's, but safe for every importer: FMI 2 loggers treat the message as a printf
        format (a bare '%' reads varargs that are not there) and some copy it into a fixed buffer
        (fmpy's proxy: a long traceback crashed the process). Escape '%' and keep it short."""
        text = str(msg)
        if len(text) > _MAX_LOG:
            text = text[:_MAX_LOG - 15] + " [... cut ...]"
        super().log(text.replace("%", "%%"), status, category)

    def fail(self, exc: BaseException, where: str):
        """Send the physics' message to the importer's logger, then re-raise.

        Parameter errors and broken model assumptions are the user's to fix:
        they are logged as errors with the message alone. Anything else is a
        bug and is logged with its traceback.
        """
        if isinstance(exc, (ParameterError, ModelAssumptionError)):
            msg = f"{self.instance_name}: {where}: {exc}"
        else:
            msg = f"{self.instance_name}: {where}: internal error {exc!r} {_where(exc)}"
        self.log(msg, Fmi2Status.error)
        exc._tlp_logged = True
        raise exc

    # ------------------------------------------------------------- XML
    def to_xml(self, model_options=dict()) -> Element:
        root = super().to_xml(model_options)
        for sv in root.find("ModelVariables"):
            name = sv.get("name")
            unit = self._units.get(name)
            if unit:
                sv.find("Real").set("unit", unit)
            if name in self._bounds:
                el = sv.find("Real")
                el = sv.find("Integer") if el is None else el
                for attr, b in zip(("min", "max"), self._bounds[name]):
                    if b is not None and el is not None:
                        el.set(attr, f"{b:.16g}" if isinstance(b, float) else str(int(b)))
        if not self._units:
            return root
        defs = Element("UnitDefinitions")
        for unit in sorted(set(self._units.values())):
            u = SubElement(defs, "Unit", name=unit)
            base = BASE_UNITS.get(unit)
            if base:
                SubElement(u, "BaseUnit", {k: str(v) for k, v in base.items()})
        cosim = list(root).index(root.find("CoSimulation"))
        root.insert(cosim + 1, defs)
        return root


_guard_class(TlpSlave)
