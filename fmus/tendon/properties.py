"""Tendon properties (paper, Table 1) and the values derived from them (section areas, EI, masses, net buoyancy)."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

from fmus.common.checks import ParameterError, check_int, check_range

__all__ = ["TendonProperties"]


@dataclass(frozen=True)
class TendonProperties:
    """Geometry, material and hydrodynamic coefficients of the tendon; SI units.

    Parameters
    ----------
    length : unstretched length l [m] (470)
    outer_diameter, inner_diameter : [m] (0.6096, 0.5890)
    density : steel density [kg/m3] (7800)
    youngs_modulus : E [Pa] (204e9)
    water_density : [kg/m3] (1025)
    g : gravity [m/s2] (9.81)
    CD, CM : Morison drag and inertia coefficients [-] (1.0, 2.0); CA = CM - 1
    n_segments : finite-difference segments N (the nodes carrying wave
        loads are the N nodes above the anchor) (50)
    rayleigh_beta : stiffness-proportional structural damping C = beta K [s] (0)
    max_substep : largest internal time step [s] (0.05: one substep per default macro step; the
        coupling holds the step-average hinge force, and substeps that resolve the top's motion under
        that held force are wrong for a heavy hull: docs/coupling.md)
    """

    length: float = 470.0
    outer_diameter: float = 0.6096
    inner_diameter: float = 0.5890
    density: float = 7800.0
    youngs_modulus: float = 204e9
    water_density: float = 1025.0
    g: float = 9.81
    CD: float = 1.0
    CM: float = 2.0
    n_segments: int = 50
    rayleigh_beta: float = 0.0
    max_substep: float = 0.05

    def __post_init__(self):
        check_range("length", self.length, 0.0, lo_open=True, unit="m")
        check_range("outer_diameter", self.outer_diameter, 0.0, lo_open=True, unit="m")
        check_range("inner_diameter", self.inner_diameter, 0.0, self.outer_diameter, hi_open=True, unit="m")
        check_range("density", self.density, 0.0, lo_open=True, unit="kg/m3")
        check_range("youngs_modulus", self.youngs_modulus, 0.0, unit="Pa")
        check_range("water_density", self.water_density, 0.0, unit="kg/m3")
        check_range("g", self.g, 0.0, lo_open=True, unit="m/s2")
        check_range("CD", self.CD, 0.0, unit="")
        check_range("CM", self.CM, 1.0, unit="")
        check_int("n_segments", self.n_segments, 2, 100000)
        check_range("rayleigh_beta", self.rayleigh_beta, 0.0, unit="s")
        check_range("max_substep", self.max_substep, 0.0, lo_open=True, unit="s")

    @classmethod
    def from_mapping(cls, values: dict) -> "TendonProperties":
        names = {f.name for f in fields(cls)}
        unknown = set(values) - names
        if unknown:
            raise ParameterError(sorted(unknown)[0], values[sorted(unknown)[0]],
                                 "one of the tendon properties " + ", ".join(sorted(names)),
                                 problem="is not a tendon property")
        return cls(**values)

    # ---------------------------------------------------------------- derived
    @property
    def steel_area(self) -> float:
        """As = pi/4 (Do^2 - Di^2) [m2]."""
        return math.pi / 4 * (self.outer_diameter**2 - self.inner_diameter**2)

    @property
    def displaced_area(self) -> float:
        """Ao = pi/4 Do^2 [m2]: the sealed tendon displaces its whole outer section."""
        return math.pi / 4 * self.outer_diameter**2

    @property
    def area_moment(self) -> float:
        """I = pi/64 (Do^4 - Di^4) [m4]."""
        return math.pi / 64 * (self.outer_diameter**4 - self.inner_diameter**4)

    @property
    def EI(self) -> float:
        """Bending stiffness [N m2]."""
        return self.youngs_modulus * self.area_moment

    @property
    def structural_mass(self) -> float:
        """rhoT As [kg/m]."""
        return self.density * self.steel_area

    @property
    def added_mass(self) -> float:
        """CA rho Ao [kg/m]."""
        return (self.CM - 1.0) * self.water_density * self.displaced_area

    @property
    def mass_per_length(self) -> float:
        """m = rhoT As + CA rho Ao [kg/m]: what accelerates laterally."""
        return self.structural_mass + self.added_mass

    @property
    def net_buoyancy(self) -> float:
        """q = (rho Ao - rhoT As) g [N/m], upward positive (the paper's tendon floats)."""
        return (self.water_density * self.displaced_area - self.structural_mass) * self.g
