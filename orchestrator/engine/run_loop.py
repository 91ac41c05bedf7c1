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

from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["Observer", "LoopEnd", "run_loop", "RunResult"]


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


def run_loop(system, n_steps: int, h: float, observers=(), stop_on: tuple = ()) -> LoopEnd:
    t = 0.0
    for o in observers:
        o.started(system, t)
    error = None
    try:
        for n in range(n_steps):
            system.step(n * h, h)
            t = (n + 1) * h
            for o in observers:
                o.step_complete(system, n + 1, t)
    except stop_on as exc:
        error = exc
    finally:
        for o in observers:
            o.finished(system, t)
    return LoopEnd(t, error)


@dataclass
class RunResult:
    status: str                     # "completed" or "failed"
    out_dir: Path | None
    end_time: float                 # [s]
    wall_time: float                # [s]
    message: str = ""
    diagnostics: dict = field(default_factory=dict)
    timing: dict = field(default_factory=dict)
    columns: list = field(default_factory=list)
    extra: dict = field(default_factory=dict)   # what the solver adds to run.json
