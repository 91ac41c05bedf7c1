"""``ijcsa``: interface-Jacobian force/force coupling with rollback (Sicklinger et al. 2014; docs/coupling.md).

Predict with the last force, form the joint residual
``g = (v_A - v_B) + beta (x_A - x_B) / H`` and its Jacobian from the two
bodies' compliances, correct the force, roll back and step again;
``iterations`` > 1 repeats it as a Newton iteration. Stable for any mass
ratio when the compliances are exact (the massless spring's are).
"""
from __future__ import annotations

from orchestrator.engine.coupling.base import CouplingAlgorithm, norm2, solve2

__all__ = ["Ijcsa"]


class Ijcsa(CouplingAlgorithm):
    """Interface-Jacobian force/force coupling with rollback (predictor plus ``iterations`` correctors)."""

    name = "ijcsa"

    @classmethod
    def options(cls, run):
        return {**super().options(run), "tol": float(run["coupling_joint_tol"])}

    def __init__(self, a, b, lam0, beta=0.5, iterations: int = 1, tol: float = 0.0, extrapolate=True):
        super().__init__(a, b, lam0, beta, extrapolate)
        self.iterations = int(iterations)
        self.tol = float(tol)

    def _step_impl(self, t, h, sa, sb):
        lam = self.predictor(h)
        xa, va, Cxa, Cva = self.a.step(t, h, lam)
        xb, vb, Cxb, Cvb = self.b.step(t, h, lam)
        done = 0
        for k in range(self.iterations):
            g = (va - vb) + self.beta * (xa - xb) / h
            if self.tol > 0 and norm2(g) <= self.tol:
                break
            J = (Cva - Cvb) + self.beta / h * (Cxa - Cxb)
            lam = lam - solve2(J, g)
            self.a.restore(sa)
            self.b.restore(sb)
            xa, va, Cxa, Cva = self.a.step(t, h, lam)
            xb, vb, Cxb, Cvb = self.b.step(t, h, lam)
            done = k + 1
        rep = self._report(lam, xa, va, xb, vb, h, done)
        rep.tolerance = self.tol
        # with no tolerance the scheme runs its fixed number of correctors: nothing to miss
        rep.converged = not (self.tol > 0 and rep.residual > self.tol)
        return rep
