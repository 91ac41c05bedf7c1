"""Coupling algorithms for two bodies that meet at one joint (the hull and the tendon at the hinge).

Contract. A *body* (:class:`Body`) takes the joint force ``lam`` (2 components,
the force on the tendon top; the hull feels ``-lam``) held over a macro
step, and reports its joint position ``x`` and velocity ``v`` at the step's
end with the step compliances ``Cx = dx/dlam`` and ``Cv = dv/dlam`` (2 x 2).
It can save and restore its state. A coupling algorithm
(:class:`CouplingAlgorithm`) advances both bodies over one macro step and
returns the force it used and its diagnostics. The same contract serves
FMU-backed bodies (``orchestrator.engine.bodies``) and in-process fakes (tests).

Algorithms (``ALGORITHMS``, chosen by name):

- ``ijcsa`` (default): interface-Jacobian force/force coupling with rollback
  (Sicklinger et al. 2014; docs/coupling.md): predict with the last force, form
  the joint residual ``g = (v_A - v_B) + beta (x_A - x_B) / H`` and its
  Jacobian from the compliances, correct the force, roll back and step
  again; ``iterations`` > 1 repeats it as a Newton iteration. Stable for
  any mass ratio.

``explicit-hull-motion`` is the motion/force exchange without correction,
kept to show where its loop gain exceeds one (docs/coupling.md, "The
explicit schemes"); the exchange the other way ("hull receives force")
needs a tendon that takes a prescribed motion, not built yet.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Body", "MotionBody", "StepReport", "CouplingAlgorithm", "Ijcsa", "MotionForceNewton",
           "ExplicitMotionForce", "ALGORITHMS", "make_algorithm"]


def _norm(v) -> float:
    return math.hypot(float(v[0]), float(v[1]))


def _solve2(J, r) -> np.ndarray:
    """J^-1 r for a 2 x 2 J (Cramer's rule: numpy's solve costs 40 times more at this size)."""
    a, b, c, d = float(J[0, 0]), float(J[0, 1]), float(J[1, 0]), float(J[1, 1])
    det = a * d - b * c
    if det == 0.0 or not math.isfinite(det):
        raise np.linalg.LinAlgError(f"singular coupling Jacobian {J.tolist()}")
    return np.array([(d * r[0] - b * r[1]) / det, (a * r[1] - c * r[0]) / det])


class MotionBody:
    """A body that takes the joint's end state (x, v: 4 numbers) and gives the step-average joint force
    (on the tendon) with its derivative in that end state (the step impedance, 2 x 4)."""

    def save(self):
        raise NotImplementedError

    def restore(self, state):
        raise NotImplementedError

    def free(self, state):
        pass

    def step_motion(self, t: float, h: float, end_state: np.ndarray):
        """Advance from t to t + h along a path to ``end_state``; return (force, Z)."""
        raise NotImplementedError


class Body:
    """What a coupling algorithm needs from one side of the joint."""

    def save(self):
        raise NotImplementedError

    def restore(self, state):
        raise NotImplementedError

    def free(self, state):
        pass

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

    Subclasses implement ``_step_impl``. The base keeps the last force and
    the history the predictor may use.
    """

    name = "base"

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
        rep = self._step_impl(t, h)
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

    def _step_impl(self, t: float, h: float) -> StepReport:
        raise NotImplementedError

    def _report(self, lam, xa, va, xb, vb, h, iterations):
        g = (va - vb) + self.beta * (xa - xb) / h
        # the hull feels -lam at va, the tendon lam at vb: net power into the joint
        e = float(lam @ (vb - va)) * h
        return StepReport(lam.copy(), _norm(g), e, iterations, xa - xb)


class Ijcsa(CouplingAlgorithm):
    """Interface-Jacobian force/force coupling with rollback (predictor plus ``iterations`` correctors)."""

    name = "ijcsa"

    def __init__(self, a, b, lam0, beta=0.5, iterations: int = 1, tol: float = 0.0, extrapolate=True):
        super().__init__(a, b, lam0, beta, extrapolate)
        self.iterations = int(iterations)
        self.tol = float(tol)

    def _step_impl(self, t, h):
        sa, sb = self.a.save(), self.b.save()
        try:
            lam = self.predictor(h)
            xa, va, Cxa, Cva = self.a.step(t, h, lam)
            xb, vb, Cxb, Cvb = self.b.step(t, h, lam)
            done = 0
            for k in range(self.iterations):
                g = (va - vb) + self.beta * (xa - xb) / h
                if self.tol > 0 and _norm(g) <= self.tol:
                    break
                J = (Cva - Cvb) + self.beta / h * (Cxa - Cxb)
                lam = lam - _solve2(J, g)
                self.a.restore(sa)
                self.b.restore(sb)
                xa, va, Cxa, Cva = self.a.step(t, h, lam)
                xb, vb, Cxb, Cvb = self.b.step(t, h, lam)
                done = k + 1
            rep = self._report(lam, xa, va, xb, vb, h, done)
            rep.tolerance = self.tol
            # with no tolerance the scheme runs its fixed number of correctors: nothing to miss
            rep.converged = not (self.tol > 0 and rep.residual > self.tol)
            if not rep.converged:
                self._rollback(sa, sb)
        except BaseException:
            self._rollback(sa, sb)
            raise
        finally:
            self.a.free(sa)
            self.b.free(sb)
        return rep


class MotionForceNewton(CouplingAlgorithm):
    """The hull takes the tendon top's motion, the tendon takes the hull's force; Newton on the force.

    Per macro step: save both; step the tendon with the predicted force
    lam*, which gives its top's end state S(lam*) and compliance dS/dlam;
    step the hull along a path to that end state, which gives the
    step-average hinge force R and the impedance Z = dR/dS; the residual
    r = R - lam and its Jacobian Z dS/dlam - I give the corrected force;
    restore both and step again, until the force residual is below
    ``rel_tol`` of the force or after ``iterations`` correctors (the hull's
    impedance is an approximate Newton matrix: a heavy hull needs 2 to 4). The joint's motion
    matches by construction (the hull follows the tendon); what is left is
    a force residual |R - lam|. With ``iterations = 0`` it is the explicit
    exchange "hull receives motion, tendon receives force" (docs/coupling.md)
    (zero-order hold of the last force), kept to show where it fails.
    Body ``a`` is the motion body (hull), ``b`` the force body (tendon).
    """

    name = "newton-motion-force"

    def __init__(self, a: MotionBody, b: Body, lam0, beta=0.5, iterations: int = 5, rel_tol: float = 1e-6,
                 extrapolate=True):
        super().__init__(a, b, lam0, beta, extrapolate)
        self.iterations = int(iterations)
        self.rel_tol = float(rel_tol)

    def _step_impl(self, t, h):
        sa, sb = self.a.save(), self.b.save()
        try:
            lam = self.predictor(h) if self.iterations > 0 else self.lam.copy()
            xb, vb, Cx, Cv = self.b.step(t, h, lam)
            R, Z = self.a.step_motion(t, h, np.concatenate([xb, vb]))
            done = 0
            for k in range(self.iterations):
                r = R - lam
                if _norm(r) <= self.rel_tol * max(_norm(lam), 1.0):
                    break
                # J = Z dS/dlam - I, with dS/dlam = [Cx; Cv] (4 x 2)
                J = Z[:, :2] @ Cx + Z[:, 2:] @ Cv
                J[0, 0] -= 1.0
                J[1, 1] -= 1.0
                lam = lam - _solve2(J, r)
                self.a.restore(sa)
                self.b.restore(sb)
                xb, vb, Cx, Cv = self.b.step(t, h, lam)
                R, Z = self.a.step_motion(t, h, np.concatenate([xb, vb]))
                done = k + 1
            # the force the tendon felt was lam; the hull's was R: their difference is the coupling's error
            e = float((R - lam) @ vb) * h
            rep = StepReport(lam.copy(), _norm(R - lam), e, done, np.zeros(2))
            if self.iterations == 0:
                rep.force = R.copy()      # explicit: the hull's reaction is the next step's force
                rep.force_used = lam.copy()
            else:
                rep.tolerance = self.rel_tol * max(_norm(lam), 1.0)
                rep.converged = rep.residual <= rep.tolerance
                if not rep.converged:
                    self._rollback(sa, sb)
        except BaseException:
            self._rollback(sa, sb)
            raise
        finally:
            self.a.free(sa)
            self.b.free(sb)
        return rep


class ExplicitMotionForce(MotionForceNewton):
    """Explicit "hull receives motion, tendon receives force" (zero-order hold, no correction)."""

    name = "explicit-hull-motion"

    def __init__(self, a, b, lam0, beta=0.5, iterations: int = 0, rel_tol: float = 0.0, extrapolate=False):
        super().__init__(a, b, lam0, beta, 0, 0.0, False)


ALGORITHMS = {cls.name: cls for cls in (MotionForceNewton, Ijcsa, ExplicitMotionForce)}
# The explicit fixed-step (Jacobi) exchange of generic FMI masters: not a two-body algorithm but a way
# of stepping the whole system, run by the master itself (orchestrator/engine/cosimulation.py).
JACOBI = "explicit-jacobi"
SCHEMES = ("auto", *ALGORITHMS, JACOBI)


def make_algorithm(name: str, a: Body, b: Body, lam0, **options) -> CouplingAlgorithm:
    try:
        cls = ALGORITHMS[name]
    except KeyError:
        raise ValueError(f"unknown coupling scheme {name!r}: choose one of {', '.join(ALGORITHMS)}") from None
    return cls(a, b, lam0, **options)
