"""The contract of a coupling scheme for two bodies that meet at one joint (hull and tendon at the hinge).

A *body* (:class:`Body`) takes the joint force ``lam`` (2 components, the
force on the tendon top; the hull feels ``-lam``) held over a macro step,
and reports its joint position ``x`` and velocity ``v`` at the step's end
with the step compliances ``Cx = dx/dlam`` and ``Cv = dv/dlam`` (2 x 2). A
*motion body* (:class:`MotionBody`) takes the joint's end state instead and
gives the step-average force with its impedance. Both can save and restore
their state. A coupling algorithm (:class:`CouplingAlgorithm`) advances both
bodies over one macro step and returns a :class:`StepReport`. The same
contract serves FMU-backed bodies (``orchestrator.engine.bodies``) and
in-process fakes (tests).

A scheme declares what it needs of the run: ``hull_takes_motion`` (the hull
FMU in ``hinge_mode = prescribed``), the unit of its residual, and
``options(run)``, the keyword arguments it takes from the scenario's
``[run]`` section, checked there (as scipy's ``OdeSolver`` subclasses
validate their own options).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Body", "MotionBody", "StepReport", "CouplingAlgorithm", "norm2", "solve2"]


def norm2(v) -> float:
    return math.hypot(float(v[0]), float(v[1]))


def solve2(J, r) -> np.ndarray:
    """J^-1 r for a 2 x 2 J (Cramer's rule: numpy's solve costs 40 times more at this size)."""
    a, b, c, d = float(J[0, 0]), float(J[0, 1]), float(J[1, 0]), float(J[1, 1])
    det = a * d - b * c
    if det == 0.0 or not math.isfinite(det):
        raise np.linalg.LinAlgError(f"singular coupling Jacobian {J.tolist()}")
    return np.array([(d * r[0] - b * r[1]) / det, (a * r[1] - c * r[0]) / det])


class _SavedState:
    """What every body offers a coupling algorithm: its state saved, restored and freed."""

    def save(self):
        raise NotImplementedError

    def restore(self, state):
        raise NotImplementedError

    def free(self, state):
        pass


class MotionBody(_SavedState):
    """A body that takes the joint's end state (x, v: 4 numbers) and gives the step-average joint force
    (on the tendon) with its derivative in that end state (the step impedance, 2 x 4)."""

    def step_motion(self, t: float, h: float, end_state: np.ndarray):
        """Advance from t to t + h along a path to ``end_state``; return (force, Z)."""
        raise NotImplementedError


class Body(_SavedState):
    """What a coupling algorithm needs from one side of the joint."""

    def step(self, t: float, h: float, lam: np.ndarray):
        """Advance from t to t + h with the joint force held; return (x, v, Cx, Cv)."""
        raise NotImplementedError


@dataclass
class StepReport:
    force: np.ndarray            # joint force used for the step [N]
    residual: float              # |g| after the step [m/s], or the force residual [N]
    energy_residual: float       # (P_A + P_B) H: power into the joint over the step [J]
    iterations: int
    gap: np.ndarray = field(default_factory=lambda: np.zeros(2))  # x_A - x_B [m]
    converged: bool = True       # False: the residual stayed above the tolerance; both bodies were
                                 # restored to the step's start and nothing was accepted
    tolerance: float = 0.0       # what the residual had to reach


class CouplingAlgorithm:
    """Base class: ``step(t, h)`` advances bodies ``a`` (hull) and ``b`` (tendon) by one macro step.

    Subclasses implement ``_step_impl(t, h, sa, sb)`` with both bodies' states at the step's start
    saved (``sa``, ``sb``, to restore between correctors). The base saves and frees them, and rolls
    both bodies back when the step does not converge or raises; it keeps the last force and the
    history the predictor may use.
    """

    name = "base"
    hull_takes_motion = False          # the hull FMU runs in hinge_mode = prescribed
    residual_unit = "m/s"              # of StepReport.residual
    residual_meaning = "joint residual |g|"

    @classmethod
    def options(cls, run: dict) -> dict:
        """The keyword arguments of this scheme from a scenario's ``[run]`` section."""
        return {"beta": float(run["coupling_beta"]), "iterations": int(run["coupling_iterations"])}

    def __init__(self, a: Body, b: Body, lam0, beta: float = 0.5, extrapolate: bool = True):
        self.a, self.b = a, b
        self.lam = np.array(lam0, dtype=float)
        self.lam_prev = self.lam.copy()
        self.beta = float(beta)
        self.extrapolate = extrapolate
        self.steps = 0
        self._h = self._h_prev = None

    def predictor(self, h: float | None = None) -> np.ndarray:
        """The force to start a step of ``h`` [s] with: linear in time through the last two accepted."""
        if self.extrapolate and self.steps >= 2:
            if h is None or h == self._h == self._h_prev:
                return 2 * self.lam - self.lam_prev
            return self.lam + (self.lam - self.lam_prev) * (h / self._h)
        return self.lam.copy()

    def step(self, t: float, h: float) -> StepReport:
        """Advance both bodies by one step. A report with ``converged = False`` accepted nothing: the
        bodies are back at t, for the caller to retry smaller or stop."""
        sa, sb = self.a.save(), self.b.save()
        try:
            rep = self._step_impl(t, h, sa, sb)
            if not rep.converged:
                self._rollback(sa, sb)
        except BaseException:
            self._rollback(sa, sb)
            raise
        finally:
            self.a.free(sa)
            self.b.free(sb)
        if rep.converged:
            self.lam_prev, self.lam = self.lam, rep.force.copy()
            self._h_prev, self._h = self._h, h
            self.steps += 1
        return rep

    def _rollback(self, sa, sb):
        """Both bodies back to the step's start (a failed step must leave nothing behind)."""
        for body, st in ((self.a, sa), (self.b, sb)):
            try:
                body.restore(st)
            except Exception:  # noqa: BLE001 - the first error is the one to report
                pass

    def _step_impl(self, t: float, h: float, sa, sb) -> StepReport:
        raise NotImplementedError

    def _report(self, lam, xa, va, xb, vb, h, iterations):
        g = (va - vb) + self.beta * (xa - xb) / h
        # the hull feels -lam at va, the tendon lam at vb: net power into the joint
        e = float(lam @ (vb - va)) * h
        return StepReport(lam.copy(), norm2(g), e, iterations, xa - xb)
