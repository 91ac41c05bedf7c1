"""The one run loop every solver uses, and the observers it tells about each completed step.

A *system* advances by ``step(t, h)`` from t to t + h [s] and gives its
state as ``sample()`` (:class:`~orchestrator.engine.outputs.Sample`). The
coupled FMUs, the explicit Jacobi exchange and the monolithic reference are
such systems. :func:`run_loop` steps one from 0 to ``n_steps`` H, with time
``n H``, never accumulated, and calls every observer's ``step_complete``
after each step (libcosim's observer pattern: observers only read). A step
that raises one of ``stop_on`` ends the loop; what the observers had is
kept, and the error is returned with the time reached.
"""
from __future__ import annotations

import signal
import threading
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["Observer", "LoopEnd", "run_loop", "RunResult", "Interrupted", "end_status", "stop_requests"]


class Observer:
    """Told of the run's start, of each completed step and of its end; reads, never writes."""

    def started(self, system, t: float) -> None:
        pass

    def step_complete(self, system, n: int, t: float) -> None:
        """Step ``n`` (1, 2, ...) is done; the system is at time t [s]."""

    def finished(self, system, t: float) -> None:
        pass


@dataclass
class LoopEnd:
    time: float                     # the last instant completed [s]
    error: BaseException | None     # what stopped the run early, or None


class Interrupted(Exception):
    """The user asked the run to stop (Ctrl-C, SIGTERM): it ends after the step under way."""

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(f"interrupted by {signal.Signals(signum).name}")


class _StopRequests:
    """SIGINT and SIGTERM turned into a request the loop reads between steps, so that a Ctrl-C never
    lands inside an FMU's Python code (where pythonfmu reports it as the FMU's failure). A second
    SIGINT raises KeyboardInterrupt at once. Only in the main thread (a worker's loop is stopped by
    its process)."""

    active = None   # the outermost one in force: nested uses share it

    def __init__(self):
        self.signum = None
        self._old = {}
        self._outer = None

    def _handler(self, signum, frame):
        if self.signum is not None and signum == signal.SIGINT:
            raise KeyboardInterrupt
        self.signum = signum

    def __enter__(self):
        if _StopRequests.active is not None:
            self._outer = _StopRequests.active
            return self._outer
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._old[sig] = signal.signal(sig, self._handler)
            _StopRequests.active = self
        return self

    def __exit__(self, *exc):
        if self._outer is None and _StopRequests.active is self:
            _StopRequests.active = None
            for sig, old in self._old.items():
                signal.signal(sig, old)
        return False


def stop_requests() -> _StopRequests:
    """A context in which SIGINT and SIGTERM are requests to stop (``.signum``), not exceptions."""
    return _StopRequests()


def run_loop(system, n_steps: int, h: float, observers=(), stop_on: tuple = ()) -> LoopEnd:
    t = 0.0
    for o in observers:
        o.started(system, t)
    error = None
    try:
        with stop_requests() as stop:
            for n in range(n_steps):
                system.step(n * h, h)
                t = (n + 1) * h
                for o in observers:
                    o.step_complete(system, n + 1, t)
                if stop.signum is not None:
                    error = Interrupted(stop.signum)
                    break
    except stop_on as exc:
        error = exc
    finally:
        for o in observers:
            o.finished(system, t)
    return LoopEnd(t, error)


def end_status(end: LoopEnd) -> tuple[str, str]:
    """(status, message) of a loop's end: completed, interrupted (by the user) or failed."""
    if end.error is None:
        return "completed", ""
    if isinstance(end.error, Interrupted):
        return "interrupted", f"run {end.error} at t = {end.time:g} s"
    return "failed", f"run stopped at t = {end.time:g} s: {end.error}"


@dataclass
class RunResult:
    status: str                     # "completed", "failed" or "interrupted"
    out_dir: Path | None
    end_time: float                 # [s]
    wall_time: float                # [s]
    message: str = ""
    diagnostics: dict = field(default_factory=dict)
    timing: dict = field(default_factory=dict)
    columns: list = field(default_factory=list)
    extra: dict = field(default_factory=dict)   # what the solver adds to run.json
