"""Hull and fluid properties (paper, Tables 1-2, and section 6's volume factor)."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

from fmus.common.checks import ParameterError, check_int, check_range

__all__ = ["HullProperties"]


@dataclass(frozen=True)
class HullProperties:
    """Rigid hollow cylinder pinned at its bottom end; SI units.

    Parameters
    ----------
    length : hull length LH [m] (50)
    outer_diameter : DH [m] (30); inner_diameter [m] (29) is not used by the
        dynamics (mass and inertia are given) and is kept for the record
    mass : M [kg] (Case 1: 453; Case 2: 4.53e6)
    inertia_cm : Jcm, pitch moment of inertia about the centre of mass [kg m2] (171; Case 2 1.71e6)
    cm_height : a, centre of mass above the hinge along the axis [m] (LH/2 = 25)
    volume_factor : f_V, factor on the submerged volume (paper section 6: 0.25); in (0, 10], above 1
        for a hull that displaces more than its column (pontoons)
    water_depth : d, mean water level above the sea floor [m] (500)
    water_density : [kg/m3] (1025); g [m/s2] (9.81)
    CD, CM : Morison drag and inertia coefficients on the column [-] (1.0, 2.0)
    CA_body : lateral added-mass coefficient on the hull's own acceleration [-]
        (default 0: see docs/model-decisions.md)
    inertia_volume_scaling : apply volume_factor to the Morison inertia force too (True, default): the
        Froude-Krylov and added-mass forces go with the displaced volume that the factor reduces
    n_strips : Morison strips from the hinge to the free surface (10)
    max_pitch : largest |pitch| accepted [rad] (pi/4)
    max_substep : largest internal time step [s] (0.01: five substeps per default macro step; 0.05 is 2.5 times faster and drifts by 3-5 % over 600 s of a resonant response)
    hht_alpha : HHT-alpha parameter of the integrator, in [-1/3, 0] (-0.05)
    """

    length: float = 50.0
    outer_diameter: float = 30.0
    inner_diameter: float = 29.0
    mass: float = 453.0
    inertia_cm: float = 171.0
    cm_height: float = 25.0
    volume_factor: float = 0.25
    water_depth: float = 500.0
    water_density: float = 1025.0
    g: float = 9.81
    CD: float = 1.0
    CM: float = 2.0
    CA_body: float = 0.0
    inertia_volume_scaling: bool = True
    n_strips: int = 10
    max_pitch: float = math.pi / 4
    max_substep: float = 0.01
    hht_alpha: float = -0.05

    def __post_init__(self):
        check_range("length", self.length, 0.0, lo_open=True, unit="m")
        check_range("outer_diameter", self.outer_diameter, 0.0, lo_open=True, unit="m")
        check_range("inner_diameter", self.inner_diameter, 0.0, self.outer_diameter, hi_open=True, unit="m")
        check_range("mass", self.mass, 0.0, lo_open=True, unit="kg")
        check_range("inertia_cm", self.inertia_cm, 0.0, lo_open=True, unit="kg.m2")
        check_range("cm_height", self.cm_height, 0.0, self.length, unit="m")
        check_range("volume_factor", self.volume_factor, 0.0, 10.0, lo_open=True)
        check_range("water_depth", self.water_depth, 0.0, lo_open=True, unit="m")
        check_range("water_density", self.water_density, 0.0, lo_open=True, unit="kg/m3")
        check_range("g", self.g, 0.0, lo_open=True, unit="m/s2")
        check_range("CD", self.CD, 0.0)
        check_range("CM", self.CM, 0.0)
        check_range("CA_body", self.CA_body, 0.0)
        check_int("n_strips", self.n_strips, 1, 10000)
        check_range("max_pitch", self.max_pitch, 0.0, math.pi / 2, lo_open=True, hi_open=True, unit="rad")
        check_range("max_substep", self.max_substep, 0.0, lo_open=True, unit="s")
        check_range("hht_alpha", self.hht_alpha, -1.0 / 3.0, 0.0)

    @classmethod
    def from_mapping(cls, values: dict) -> "HullProperties":
        names = {f.name for f in fields(cls)}
        for k in values:
            if k not in names:
                raise ParameterError(k, values[k], "one of the hull properties " + ", ".join(sorted(names)),
                                     problem="is not a hull property")
        return cls(**values)

    @property
    def radius(self) -> float:
        return 0.5 * self.outer_diameter

    @property
    def section_area(self) -> float:
        """pi DH^2 / 4 [m2]."""
        return math.pi * self.radius**2

    @property
    def inertia_hinge(self) -> float:
        """J_H = Jcm + M a^2 [kg m2]: pitch inertia about the hinge."""
        return self.inertia_cm + self.mass * self.cm_height**2
