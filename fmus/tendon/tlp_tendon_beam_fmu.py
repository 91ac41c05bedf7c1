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
        m = BeamTendon(props, top_tension=self.hinge_fx)
        m.set_state(m.static_shape(self.initial_top_offset, self.hinge_fx), top_force=(self.hinge_fx, 0.0))
        return m

    def bottom_tension_of(self):
        return float(self.model.effective_tension()[0])
