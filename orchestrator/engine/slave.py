"""The one layer of the orchestrator that talks FMI: a co-simulation slave over fmpy's ``FMU2Slave``.

Everything above this module speaks names and numpy arrays. Every FMI call
goes through here, and a failing call raises :class:`FmuError` carrying the
FMU's own log messages (pythonfmu reports Python exceptions only through the
logger, so without this an error inside an FMU would be opaque).
"""
from __future__ import annotations

import ctypes
import shutil
from ctypes import CFUNCTYPE, c_double, c_int, c_size_t, c_void_p
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

__all__ = ["Slave", "FmuError", "LogRecord", "RealPort"]

_STATUS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]


@dataclass(frozen=True)
class LogRecord:
    instance: str
    status: str
    category: str
    message: str


class FmuError(RuntimeError):
    """An FMI call failed; ``messages`` holds what the FMU logged, ``status`` the FMI status name."""

    def __init__(self, instance: str, function: str, status: str, messages: list[str]):
        self.instance, self.function, self.status, self.messages = instance, function, status, messages
        own = [m for m in messages if not m.startswith("Fatal py exception")] or messages
        detail = ("\n  " + "\n  ".join(own)) if own else ""
        super().__init__(f"FMU '{instance}': {function} returned {status}{detail}")


_GET_SET = CFUNCTYPE(c_int, c_void_p, c_void_p, c_size_t, c_void_p)
_DO_STEP = CFUNCTYPE(c_int, c_void_p, c_double, c_double, c_int)
_STATE_PTR = CFUNCTYPE(c_int, c_void_p, c_void_p)        # get/free FMUstate: (component, fmi2FMUstate*)
_STATE = CFUNCTYPE(c_int, c_void_p, c_void_p)            # set FMUstate: (component, fmi2FMUstate)


class RealPort:
    """A fixed list of Real variables of one FMU, read or written with buffers built once.

    The lean path of the master's inner loop: one C call per read or write, no Python list per
    value (fmpy's ``getReal`` builds two ctypes arrays per call: about 0.2 us per value).
    ``read()`` returns the port's own buffer, overwritten by the next read: copy what you keep.
    """

    def __init__(self, slave: "Slave", refs, write: bool):
        self.slave = slave
        self.refs = np.ascontiguousarray(refs, dtype=np.uint32)
        self.values = np.zeros(self.refs.size)
        self._fn = slave._raw("fmi2SetReal" if write else "fmi2GetReal", _GET_SET)
        self._name = "setReal" if write else "getReal"
        self._args = (slave._component, self.refs.ctypes.data, self.refs.size, self.values.ctypes.data)

    def read(self) -> np.ndarray:
        self.slave._pending.clear()
        status = self._fn(*self._args)
        if status > 1:
            self.slave._failed(self._name, status)
        return self.values

    def write(self, values):
        self.values[:] = values
        self.slave._pending.clear()
        status = self._fn(*self._args)
        if status > 1:
            self.slave._failed(self._name, status)


class Slave:
    """One instance of an FMI 2.0 co-simulation FMU.

    Parameters
    ----------
    path : path of the ``.fmu`` file
    instance_name : name of this instance (used in messages)
    unzip_dir : where the FMU is extracted (a new temporary folder if None,
        removed on :meth:`close`)
    """

    def __init__(self, path, instance_name: str, unzip_dir=None):
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"FMU file not found: {path}")
        self.path = path
        self.name = instance_name
        self.md = read_model_description(str(path))
        self.variables = {v.name: v for v in self.md.modelVariables}
        self._own_dir = unzip_dir is None
        self.unzip_dir = extract(str(path)) if unzip_dir is None else str(unzip_dir)
        self.log: list[LogRecord] = []
        self._pending: list[str] = []
        self._fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip_dir,
                              modelIdentifier=self.md.coSimulation.modelIdentifier,
                              instanceName=instance_name)
        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(self._on_log)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        # No fmpy.logging.addLoggerProxy here: the proxy keeps a single global target, so with
        # several instances in one process a freed instance's callback would receive (and crash
        # on) the others' messages. The message is taken as it comes, with printf's '%%' undone.
        self._callbacks = cb  # keep alive while the FMU may call back
        self._states: list = []
        self._fatal = False
        self._initialized = False
        self._instantiated = False
        self._call("instantiate", callbacks=cb, loggingOn=True)
        self._instantiated = True
        self._component = self._fmu.component
        self._raws: dict = {}
        self._do_step = self._raw("fmi2DoStep", _DO_STEP)
        self._get_state = self._raw("fmi2GetFMUstate", _STATE_PTR)
        self._set_state = self._raw("fmi2SetFMUstate", _STATE)
        self._free_state = self._raw("fmi2FreeFMUstate", _STATE_PTR)

    # ----------------------------------------------------------------- plumbing
    def _on_log(self, env, instance, status, category, message):
        text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
        text = text.replace("%%", "%")
        cat = category.decode("utf-8", "replace") if isinstance(category, bytes) else str(category)
        rec = LogRecord(self.name, _STATUS[status] if 0 <= status < 6 else str(status), cat, text)
        self.log.append(rec)
        if status >= 2:
            self._pending.append(text)

    def _call(self, fname, *args, **kwargs):
        self._pending.clear()
        try:
            return getattr(self._fmu, fname)(*args, **kwargs)
        except FMICallException as exc:
            status = _STATUS[exc.status] if 0 <= exc.status < 6 else str(exc.status)
            self._fatal = self._fatal or exc.status >= 4
            raise FmuError(self.name, exc.function if hasattr(exc, "function") else fname,
                           status, list(self._pending)) from None
        except Exception as exc:  # instantiate returns None -> plain Exception in fmpy
            raise FmuError(self.name, fname, "failure", list(self._pending) or [str(exc)]) from None

    def _raw(self, name: str, proto):
        """The FMU's C function ``name`` with a prototype of plain pointers and numbers."""
        fn = self._raws.get(name)
        if fn is None:
            fn = self._raws[name] = proto(ctypes.cast(getattr(self._fmu.dll, name), c_void_p).value)
        return fn

    def _failed(self, function: str, status: int):
        name = _STATUS[status] if 0 <= status < 6 else str(status)
        self._fatal = self._fatal or status >= 4
        raise FmuError(self.name, function, name, list(self._pending))

    def port(self, names, write: bool = False) -> RealPort:
        """A :class:`RealPort` over the Real variables ``names`` (to read, or to write with ``write``)."""
        return RealPort(self, self.vrs(names), write)

    def port_refs(self, refs, write: bool = False) -> RealPort:
        return RealPort(self, refs, write)

    def vrs(self, names) -> list[int]:
        """Value references of ``names``; unknown names raise KeyError naming the FMU."""
        try:
            return [self.variables[n].valueReference for n in names]
        except KeyError as exc:
            raise KeyError(f"FMU '{self.name}' ({self.path.name}) has no variable {exc.args[0]!r}") from None

    def has(self, name: str) -> bool:
        return name in self.variables

    # ----------------------------------------------------------------- values
    def set(self, values: dict):
        """Set variables by name; the type comes from the model description."""
        groups: dict[str, tuple[list, list]] = {}
        for name, value in values.items():
            v = self.variables.get(name)
            if v is None:
                raise KeyError(f"FMU '{self.name}' ({self.path.name}) has no variable {name!r}")
            if isinstance(value, str) and v.type != "String":
                raise TypeError(f"FMU '{self.name}' ({self.path.name}): {name} is an {v.type}, not a String, "
                                f"so {value!r} cannot be set" + (" (a choice is set by its Integer code, given "
                                "in the variable's description)" if v.type == "Integer" else ""))
            refs, vals = groups.setdefault(v.type, ([], []))
            refs.append(v.valueReference)
            vals.append(value)
        for typ, (refs, vals) in groups.items():
            if typ == "Real":
                self._call("setReal", refs, [float(x) for x in vals])
            elif typ == "Integer":
                self._call("setInteger", refs, [int(x) for x in vals])
            elif typ == "Boolean":
                self._call("setBoolean", refs, [bool(x) for x in vals])
            else:
                self._call("setString", refs, [str(x) for x in vals])

    def set_real(self, refs, values):
        self._call("setReal", refs, list(map(float, values)))

    def get_real(self, refs) -> np.ndarray:
        return np.asarray(self._call("getReal", refs), dtype=float)

    def get(self, names) -> dict:
        """Real values by name."""
        return dict(zip(names, self.get_real(self.vrs(names))))

    # ----------------------------------------------------------------- life cycle
    def initialize(self, start_time: float = 0.0, parameters: dict | None = None,
                   inputs: dict | None = None, stop_time: float | None = None):
        """setupExperiment, parameters and start inputs, then initialisation mode in and out."""
        self._call("setupExperiment", startTime=start_time, stopTime=stop_time)
        # what was applied, for whoever writes this system for another tool (orchestrator/export/ssp.py)
        self.applied = {**(parameters or {}), **(inputs or {})}
        if parameters:
            self.set(parameters)
        # inputs before initialisation mode, as an SSP importer applies start values
        if inputs:
            self.set(inputs)
        self._call("enterInitializationMode")
        self._initialized = True
        self._call("exitInitializationMode")

    def do_step(self, t: float, h: float):
        self._pending.clear()
        status = self._do_step(self._component, t, h, 1)
        if status > 1:
            self._failed("doStep", status)

    def get_state(self):
        s = c_void_p()
        self._pending.clear()
        status = self._get_state(self._component, ctypes.addressof(s))
        if status > 1:
            self._failed("getFMUstate", status)
        self._states.append(s)
        return s

    def set_state(self, state):
        self._pending.clear()
        status = self._set_state(self._component, state.value)
        if status > 1:
            self._failed("setFMUstate", status)

    def free_state(self, state):
        self._states.remove(state)
        self._pending.clear()
        status = self._free_state(self._component, ctypes.addressof(state))
        if status > 1:
            self._failed("freeFMUstate", status)

    def close(self):
        """Free states and the instance (skipped after a fatal status, as FMI requires), remove the unzip folder.

        The shared library stays loaded: fmpy's ``freeInstance`` also unloads it, and unloading a
        pythonfmu library whose Python objects and interpreter thread outlive it corrupts the heap
        (the process aborts at exit with "corrupted double-linked list").
        """
        try:
            if self._instantiated and not self._fatal:
                for s in list(self._states):
                    try:
                        self.free_state(s)
                    except FmuError:
                        pass
                if self._initialized:
                    try:
                        self._fmu.terminate()
                    except FMICallException:
                        pass
                self._fmu.fmi2FreeInstance(self._fmu.component)
            self._instantiated = False
        finally:
            if self._own_dir:
                shutil.rmtree(self.unzip_dir, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
