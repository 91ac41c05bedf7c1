"""FMU adapter of the massless spring tendon (``fmus.tendon.spring.SpringTendon``)."""
# No "from __future__" here: pythonfmu prepends an import when it rewrites __init__ defaults.

from fmus.common.parameters import declare_on, declared
from fmus.tendon.properties import SpringProperties
from fmus.tendon.spring import SpringTendon
from fmus.tendon.tendon_fmu_base import TendonFmuBase


class TlpTendonSpring(TendonFmuBase):
    description = ("TLP tendon as a massless straight spring from the anchor to the hull hinge (the model "
                   "Adrezin & Benaroya 1999 argue against): no mass, no wave load; inextensible unless EA > 0. "
                   "Same interface as TlpTendonBeam.")
    loaded_by_waves = False

    def __init__(self, n_nodes: int = 50, **kwargs):
        super().__init__(n_nodes=n_nodes, **kwargs)
        declare_on(self, declared(SpringProperties))

    def make_model(self):
        props = SpringProperties(**{p.name: getattr(self, p.name) for p in declared(SpringProperties)})
        m = SpringTendon(props.length, props.EA, self.n_nodes, top_tension=self.hinge_fx)
        m.place(self.initial_top_offset, self.hinge_fx)
        return m

    def bottom_tension_of(self):
        return float(abs(complex(*self.model.top_force)))
