"""Hull and fluid properties (paper, Tables 1-2, and section 6's volume factor)."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

from fmus.common.checks import ParameterError
from fmus.common.parameters import check_declared, param

__all__ = ["HullProperties", "ADDED_MASS_READINGS", "RETIRED_KEYS"]

ADDED_MASS_READINGS = ("strip", "lumped", "scaled", "none")
"""The readings of the hull's added mass (``HullProperties.added_mass``)."""

RETIRED_KEYS = {
    "CA_body": "hull.CA_body was replaced by hull.added_mass (the coefficient is CM - 1; CA_body = 0 is "
               "added_mass = \"none\")",
    "inertia_volume_scaling": "hull.inertia_volume_scaling was replaced by hull.added_mass (true is "
                              "added_mass = \"scaled\", false is \"strip\")",
}
"""Keys of earlier versions, each with the one-line hint a scenario that still sets it is refused with."""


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
    CD, CM : Morison drag and inertia coefficients on the column [-] (1.0, 2.0); the added-mass
        coefficient on the hull's own acceleration is CA = CM - 1, the same fluid inertia
    added_mass : how the column's added mass CA rho pi DH^2/4 per length, and its Morison inertia force,
        enter (docs/model-decisions.md): ``strip`` (default, the paper's reading: the full section,
        spread along the wet column, normal to the axis), ``lumped`` (the paper's M-bar as written:
        the wet column's added mass lumped with the hull's mass at its centre of mass), ``scaled``
        (``strip`` with the added mass and the inertia force times ``volume_factor``: the first
        rounds' default), ``none`` (no added mass on the hull's acceleration; the inertia force on
        the full section)
    stop_on_submergence : stop the run when the waterline reaches the top face or leaves the bottom
        face (the paper's first two assumptions, the strict model); False (default): the exact wet
        volume of the cut cylinder carries on through such crossings, and the run records them
    n_strips : Morison strips from the hinge to the free surface (10)
    strip_rule : ``gauss`` (default: the strips at the points of a Gauss-Legendre rule along the wet
        column, each weighted by its weight) or ``midpoint`` (equal strips, the first rounds' rule, kept
        for the recorded references)
    max_pitch : largest |pitch| accepted [rad] (1.4, 80 degrees: the cut cylinder's geometry is exact below
        90 degrees; the paper's Case 2 at Hs 9 m swings to 1.27 rad; a run past 45 degrees is warned about)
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
    added_mass: str = param("strip", "", "How the column's added mass (CM - 1) and Morison inertia enter: strip "
                            "(the full section along the wet column), lumped (at the centre of mass, the paper's "
                            "M-bar), scaled (strip times volume_factor), none", kind=str, choices=ADDED_MASS_READINGS)
    stop_on_submergence: bool = param(False, "", "Stop when the waterline reaches the top face or leaves the "
                                      "bottom face (else the exact wet volume carries on)")
    n_strips: int = param(10, "", "Morison strips from the hinge to the free surface", 1, 10000, fmi=False)
    strip_rule: str = param("gauss", "", "Where the strips lie: gauss (Gauss-Legendre points and weights) or "
                            "midpoint (equal strips, as the first rounds' recorded references)", kind=str,
                            choices=("gauss", "midpoint"))
    max_pitch: float = param(1.4, "rad", "Largest |pitch| accepted", 0.0, math.pi / 2, lo_open=True,
                             hi_open=True)
    max_substep: float = param(0.01, "s", "Largest internal time step", 1e-6, 1.0)
    hht_alpha: float = param(-0.05, "", "HHT-alpha of the integrator, in [-1/3, 0]", -1.0 / 3.0, 0.0)

    def __post_init__(self):
        check_declared(self)
        if self.added_mass != "none" and self.CM < 1.0:
            raise ParameterError("CM", self.CM, f">= 1 with added_mass = {self.added_mass!r} (the added-mass "
                                 "coefficient CM - 1 must not be negative; added_mass = 'none' takes any CM)")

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
    def added_mass_coefficient(self) -> float:
        """CA = CM - 1 [-] on the hull's own acceleration; 0 with ``added_mass = "none"``."""
        return 0.0 if self.added_mass == "none" else self.CM - 1.0

    @property
    def inertia_scale(self) -> float:
        """The factor on the added mass and the Morison inertia force: ``volume_factor`` with
        ``added_mass = "scaled"``, else 1 (the full section)."""
        return self.volume_factor if self.added_mass == "scaled" else 1.0

    @property
    def added_mass_per_length(self) -> float:
        """m_a = (CM - 1) rho pi DH^2 / 4 [kg/m] of the wet column (times the volume factor with
        ``added_mass = "scaled"``; 0 with ``"none"``)."""
        return self.added_mass_coefficient * self.water_density * self.section_area * self.inertia_scale

    @property
    def inertia_hinge(self) -> float:
        """J_H = Jcm + M a^2 [kg m2]: pitch inertia about the hinge."""
        return self.inertia_cm + self.mass * self.cm_height**2
