"""Tendon properties (paper, Table 1) and the values derived from them (section areas, EI, masses, net buoyancy)."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

from fmus.common.checks import ParameterError
from fmus.common.parameters import check_declared, param

MAX_INITIAL_TOP_OFFSET = 100.0
"""The largest initial surge of the tendon top [m], the scenario's ``run.initial_offset`` and the tendon
FMUs' ``initial_top_offset`` alike (an offset of 10^6 m ran with status OK before)."""

__all__ = ["TendonProperties", "SpringProperties"]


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

    length: float = param(470.0, "m", "Unstretched tendon length l", 0.0, 12000.0, lo_open=True)
    outer_diameter: float = param(0.6096, "m", "Outer diameter", 0.0, 20.0, lo_open=True)
    inner_diameter: float = param(0.5890, "m", "Inner diameter", 0.0, "outer_diameter", hi_open=True)
    density: float = param(7800.0, "kg/m3", "Steel density", 0.0, 30000.0, lo_open=True)
    youngs_modulus: float = param(204e9, "Pa", "Modulus of elasticity E", 0.0, 1e13)
    water_density: float = param(1025.0, "kg/m3", "Water density", 0.0, 2000.0)
    g: float = param(9.81, "m/s2", "Gravitational acceleration", 0.0, 30.0, lo_open=True)
    CD: float = param(1.0, "", "Morison drag coefficient", 0.0, 10.0)
    CM: float = param(2.0, "", "Morison inertia coefficient (added mass CM - 1)", 1.0, 10.0)
    n_segments: int = param(50, "", "Finite-difference segments N", 2, 100000, fmi=False)
    rayleigh_beta: float = param(0.0, "s", "Stiffness-proportional structural damping", 0.0, 10.0)
    max_substep: float = param(0.05, "s", "Largest internal time step", 1e-6, 1.0)

    def __post_init__(self):
        check_declared(self)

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


@dataclass(frozen=True)
class SpringProperties:
    """The massless spring tendon: a straight link from the anchor to the hinge; SI units."""

    length: float = param(470.0, "m", "Tendon length l", 0.0, 12000.0, lo_open=True)
    EA: float = param(0.0, "N", "Axial stiffness; 0 for an inextensible chord", 0.0, 1e15)

    def __post_init__(self):
        check_declared(self)
