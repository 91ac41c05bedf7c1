"""The fluid kinematics a body takes at its stations (tendon nodes, hull strips), declared once.

``FLUID_FIELDS`` names the four fields with their units; the waves FMU gives
them per station, the bodies take them per node or strip (``system.toml``
connects them field by field).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FLUID_FIELDS", "FluidKinematics", "NodeKinematics"]

# (field, attribute of the adapters' arrays, unit, description)
FLUID_FIELDS = (("u", "_u", "m/s", "Horizontal fluid velocity"),
                ("w", "_w", "m/s", "Vertical fluid velocity"),
                ("du", "_du", "m/s2", "Horizontal fluid acceleration"),
                ("dw", "_dw", "m/s2", "Vertical fluid acceleration"))


@dataclass
class FluidKinematics:
    """Fluid velocity [m/s] and acceleration [m/s2] at a body's stations: u, du horizontal, w, dw vertical.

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
    def still(cls, n: int) -> "FluidKinematics":
        z = np.zeros(n)
        return cls(z, z.copy(), z.copy(), z.copy())

    def at(self, tau: float):
        """(u, w, du, dw) extrapolated tau [s] past the instant they describe."""
        if self.ddu is None:
            return self.u + self.du * tau, self.w + self.dw * tau, self.du, self.dw
        h = 0.5 * tau * tau
        return (self.u + self.du * tau + self.ddu * h, self.w + self.dw * tau + self.ddw * h,
                self.du + self.ddu * tau, self.dw + self.ddw * tau)


class NodeKinematics(FluidKinematics):
    """The fluid kinematics at the tendon nodes (anchor excluded)."""
