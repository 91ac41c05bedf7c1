"""The contract every tendon model keeps, so the orchestrator can swap them by name.

A tendon takes the force that the hull applies to its top, held constant
over a macro step, and the wave kinematics at its nodes at the start of the
step, and returns where its top is at the end of the step together with the
step compliance (how that end position and velocity change with the force).

Sign conventions: x is the height above the sea floor, y the horizontal
position (surge, the wave direction). The force on the tendon top is
``(fx, fy)``: ``fx`` > 0 pulls the top upward (the top tension), ``fy`` acts
in +y. The hull receives the opposite force.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["StepCompliance", "NodeKinematics"]


@dataclass(frozen=True)
class StepCompliance:
    """d(top state at the step end) / d(top force held over the step), for the interface Jacobian.

    ``position[i, j]`` = d X_i / d f_j [m/N] and ``velocity[i, j]`` = d V_i / d f_j
    [m/(N s)], with i, j in (x, y): row 0 the top height, row 1 the top surge.
    """

    position: np.ndarray
    velocity: np.ndarray


@dataclass
class NodeKinematics:
    """Fluid velocity [m/s] and acceleration [m/s2] at the tendon nodes (anchor excluded).

    ``ddu``, ``ddw`` [m/s3], optional, are the rates of the accelerations: with
    them a macro step extrapolates the kinematics to second order,
    u(tau) = u + du tau + ddu tau^2 / 2, du(tau) = du + ddu tau.
    """

    u: np.ndarray
    w: np.ndarray
    du: np.ndarray
    dw: np.ndarray
    ddu: np.ndarray | None = None
    ddw: np.ndarray | None = None

    @classmethod
    def still(cls, n: int) -> "NodeKinematics":
        z = np.zeros(n)
        return cls(z, z.copy(), z.copy(), z.copy())

    def at(self, tau: float):
        """(u, w, du, dw) extrapolated tau [s] past the instant they describe."""
        if self.ddu is None:
            return self.u + self.du * tau, self.w + self.dw * tau, self.du, self.dw
        h = 0.5 * tau * tau
        return (self.u + self.du * tau + self.ddu * h, self.w + self.dw * tau + self.ddw * h,
                self.du + self.ddu * tau, self.dw + self.ddw * tau)
