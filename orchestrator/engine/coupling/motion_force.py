"""The motion/force schemes: the hull takes the tendon top's motion, the tendon takes the hull's force.

``newton-motion-force`` (the default for the beam tendon) iterates on the
force with the hull's step impedance and the tendon's step compliance;
``explicit-hull-motion`` is the same exchange without correction, kept to
show where its loop gain exceeds one (docs/coupling.md, "The explicit
schemes").
"""
from __future__ import annotations

import numpy as np

from orchestrator.engine.coupling.base import CouplingAlgorithm, MotionBody, Body, StepReport, norm2, solve2

__all__ = ["MotionForceNewton", "ExplicitMotionForce"]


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
    hull_takes_motion = True
    residual_unit = "N"
    residual_meaning = "force residual |R - lam|"

    @classmethod
    def options(cls, run):
        return {**super().options(run), "rel_tol": float(run["coupling_rel_tol"])}

    def __init__(self, a: MotionBody, b: Body, lam0, beta=0.5, iterations: int = 5, rel_tol: float = 1e-6,
                 extrapolate=True):
        super().__init__(a, b, lam0, beta, extrapolate)
        self.iterations = int(iterations)
        self.rel_tol = float(rel_tol)

    def _step_impl(self, t, h, sa, sb):
        lam = self.predictor(h) if self.iterations > 0 else self.lam.copy()
        xb, vb, Cx, Cv = self.b.step(t, h, lam)
        R, Z = self.a.step_motion(t, h, np.concatenate([xb, vb]))
        done = 0
        for k in range(self.iterations):
            r = R - lam
            if norm2(r) <= self.rel_tol * max(norm2(lam), 1.0):
                break
            # J = Z dS/dlam - I, with dS/dlam = [Cx; Cv] (4 x 2)
            J = Z[:, :2] @ Cx + Z[:, 2:] @ Cv
            J[0, 0] -= 1.0
            J[1, 1] -= 1.0
            lam = lam - solve2(J, r)
            self.a.restore(sa)
            self.b.restore(sb)
            xb, vb, Cx, Cv = self.b.step(t, h, lam)
            R, Z = self.a.step_motion(t, h, np.concatenate([xb, vb]))
            done = k + 1
        # the force the tendon felt was lam; the hull's was R: their difference is the coupling's error
        e = float((R - lam) @ vb) * h
        rep = StepReport(lam.copy(), norm2(R - lam), e, done, np.zeros(2))
        if self.iterations == 0:
            rep.force = R.copy()      # explicit: the hull's reaction is the next step's force
            rep.force_used = lam.copy()
        else:
            rep.tolerance = self.rel_tol * max(norm2(lam), 1.0)
            rep.converged = rep.residual <= rep.tolerance
        return rep


class ExplicitMotionForce(MotionForceNewton):
    """Explicit "hull receives motion, tendon receives force" (zero-order hold, no correction)."""

    name = "explicit-hull-motion"

    @classmethod
    def options(cls, run):
        return {}

    def __init__(self, a, b, lam0, beta=0.5, iterations: int = 0, rel_tol: float = 0.0, extrapolate=False):
        super().__init__(a, b, lam0, beta, 0, 0.0, False)
