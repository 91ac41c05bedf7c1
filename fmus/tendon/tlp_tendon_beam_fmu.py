"""FMU adapter of the finite-difference beam tendon (``fmus.tendon.beam.BeamTendon``)."""
# No "from __future__" here: pythonfmu prepends an import when it rewrites __init__ defaults.

from fmus.common.parameters import declare_on, declared
from fmus.tendon.beam import BeamTendon
from fmus.tendon.properties import TendonProperties
from fmus.tendon.tendon_fmu_base import TendonFmuBase


class TlpTendonBeam(TendonFmuBase):
    description = ("TLP tendon as a tensioned, inextensible Euler-Bernoulli beam in finite differences "
                   "(Adrezin & Benaroya 1999): effective tension T_top + q (l - s), Morison drag and inertia, "
                   "pinned at the anchor, hinged to the hull; implicit Newmark integration.")

    def __init__(self, n_nodes: int = 50, **kwargs):
        super().__init__(n_nodes=n_nodes, **kwargs)
        declare_on(self, declared(TendonProperties, fmi_only=True))

    def make_model(self):
        props = TendonProperties(n_segments=self.n_nodes,
                                 **{p.name: getattr(self, p.name) for p in declared(TendonProperties, fmi_only=True)})
        T = self.hinge_fx
        m = BeamTendon(props, top_tension=T)
        v = m.static_shape(self.initial_top_offset, T)
        # the lateral force that holds the top at its offset: the tendon's pull on the hull at rest
        fy = float(T * m.tension_stiffness_product(v)[-1] + m.fixed_stiffness_product(v)[-1])
        m.set_state(v, top_force=(T, fy))
        return m

    def bottom_tension_of(self):
        return float(self.model.effective_tension()[0])
