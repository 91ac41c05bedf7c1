"""Hull and fluid properties (paper, Tables 1-2, and section 6's volume factor)."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

from fmus.common.checks import ParameterError
from fmus.common.parameters import check_declared, param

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
    CA_body : lateral added-mass coefficient of the submerged column on the hull's own acceleration [-]
        (default 1: the paper's M-bar; with ``inertia_volume_scaling`` it is scaled by ``volume_factor``
        as the Morison inertia force is; 0 switches it off: docs/model-decisions.md)
    inertia_volume_scaling : apply volume_factor to the Morison inertia force too (True, default): the
        Froude-Krylov and added-mass forces go with the displaced volume that the factor reduces
    n_strips : Morison strips from the hinge to the free surface (10)
    max_pitch : largest |pitch| accepted [rad] (pi/4)
    max_substep : largest internal time step [s] (0.01: five substeps per default macro step; 0.05 is 2.5 times faster and drifts by 3-5 % over 600 s of a resonant response)
    hht_alpha : HHT-alpha parameter of the integrator, in [-1/3, 0] (-0.05)
    """

    length: float = param(50.0, "m", "Hull length LH", 0.0, 1000.0, lo_open=True)
    outer_diameter: float = param(30.0, "m", "Outer diameter DH", 0.0, 500.0, lo_open=True)
    inner_diameter: float = param(29.0, "m", "Inner diameter (not used by the dynamics)", 0.0, "outer_diameter",
                                  hi_open=True)
    mass: float = param(453.0, "kg", "Hull mass M", 0.0, 1e12, lo_open=True)
    inertia_cm: float = param(171.0, "kg.m2", "Pitch moment of inertia about the centre of mass", 0.0, 1e18,
                                 lo_open=True)
    cm_height: float = param(25.0, "m", "Centre of mass above the hinge along the axis", 0.0, "length")
    volume_factor: float = param(0.25, "", "Factor on the submerged volume (paper: 0.25)", 0.0, 10.0, lo_open=True)
    water_depth: float = param(500.0, "m", "Mean water level above the sea floor", 0.0, 12000.0,
                                  lo_open=True)
    water_density: float = param(1025.0, "kg/m3", "Water density", 0.0, 2000.0, lo_open=True)
    g: float = param(9.81, "m/s2", "Gravity", 0.0, 30.0, lo_open=True)
    CD: float = param(1.0, "", "Morison drag coefficient of the column", 0.0, 10.0)
    CM: float = param(2.0, "", "Morison inertia coefficient of the column", 0.0, 10.0)
    CA_body: float = param(1.0, "", "Lateral added-mass coefficient of the submerged column on the hull's own "
                           "acceleration (times volume_factor with inertia_volume_scaling)", 0.0, 10.0)
    inertia_volume_scaling: bool = param(True, "", "Apply volume_factor to the Morison inertia force too")
    n_strips: int = param(10, "", "Morison strips from the hinge to the free surface", 1, 10000, fmi=False)
    max_pitch: float = param(math.pi / 4, "rad", "Largest |pitch| accepted", 0.0, math.pi / 2, lo_open=True,
                             hi_open=True)
    max_substep: float = param(0.01, "s", "Largest internal time step", 1e-6, 1.0)
    hht_alpha: float = param(-0.05, "", "HHT-alpha of the integrator, in [-1/3, 0]", -1.0 / 3.0, 0.0)

    def __post_init__(self):
        check_declared(self)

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
    def added_mass_per_length(self) -> float:
        """m_a = CA_body rho pi DH^2 / 4 [kg/m] of the submerged column, times the volume factor with
        ``inertia_volume_scaling`` (the added mass and the Morison inertia force are the same fluid
        inertia: they scale together)."""
        scale = self.volume_factor if self.inertia_volume_scaling else 1.0
        return self.CA_body * self.water_density * self.section_area * scale

    @property
    def inertia_hinge(self) -> float:
        """J_H = Jcm + M a^2 [kg m2]: pitch inertia about the hinge."""
        return self.inertia_cm + self.mass * self.cm_height**2
