"""FMU adapter of the finite-difference beam tendon (``fmus.tendon.beam.BeamTendon``)."""
# No "from __future__" here: pythonfmu prepends an import when it rewrites __init__ defaults.

from fmus.tendon.beam import BeamTendon
from fmus.tendon.properties import TendonProperties
from fmus.tendon.tendon_fmu_base import TendonFmuBase


class TlpTendonBeam(TendonFmuBase):
    description = ("TLP tendon as a tensioned, inextensible Euler-Bernoulli beam in finite differences "
                   "(Adrezin & Benaroya 1999): effective tension T_top + q (l - s), Morison drag and inertia, "
                   "pinned at the anchor, hinged to the hull; implicit Newmark integration.")

    def __init__(self, n_nodes: int = 50, **kwargs):
        super().__init__(n_nodes=n_nodes, **kwargs)
        d = TendonProperties()
        self.parameter("length", d.length, "m", "Unstretched tendon length l")
        self.parameter("outer_diameter", d.outer_diameter, "m", "Outer diameter")
        self.parameter("inner_diameter", d.inner_diameter, "m", "Inner diameter")
        self.parameter("density", d.density, "kg/m3", "Steel density")
        self.parameter("youngs_modulus", d.youngs_modulus, "Pa", "Modulus of elasticity E")
        self.parameter("water_density", d.water_density, "kg/m3", "Water density")
        self.parameter("g", d.g, "m/s2", "Gravitational acceleration")
        self.parameter("CD", d.CD, "", "Morison drag coefficient")
        self.parameter("CM", d.CM, "", "Morison inertia coefficient (added mass CM - 1)")
        self.parameter("rayleigh_beta", d.rayleigh_beta, "s", "Stiffness-proportional structural damping")
        self.parameter("max_substep", d.max_substep, "s", "Largest internal time step")

    def make_model(self):
        props = TendonProperties(
            length=self.length, outer_diameter=self.outer_diameter, inner_diameter=self.inner_diameter,
            density=self.density, youngs_modulus=self.youngs_modulus, water_density=self.water_density,
            g=self.g, CD=self.CD, CM=self.CM, n_segments=self.n_nodes, rayleigh_beta=self.rayleigh_beta,
            max_substep=self.max_substep)
        m = BeamTendon(props, top_tension=self.hinge_fx)
        m.set_state(m.static_shape(self.initial_top_offset, self.hinge_fx), top_force=(self.hinge_fx, 0.0))
        return m

    def bottom_tension_of(self):
        return float(self.model.effective_tension()[0])
