"""FMU-backed bodies for the coupling algorithms: the hull and the tendon seen through FMI only."""
from __future__ import annotations

import numpy as np

from orchestrator.coupling import Body
from orchestrator.slave import Slave

__all__ = ["FmuForceBody"]

_MOTION = ["hinge_x", "hinge_y", "hinge_vx", "hinge_vy"]
_COMPLIANCE = [f"d{a}_df{b}" for a in ("x", "y") for b in ("x", "y")] + \
              [f"dv{a}_df{b}" for a in ("x", "y") for b in ("x", "y")]


class FmuForceBody(Body):
    """An FMU that takes the hinge force (``hinge_fx``, ``hinge_fy``) and gives the hinge motion and compliance.

    ``extra`` names further outputs read in the same ``getReal`` after each
    step (kept in ``self.last``), so that a master reads each FMU once per step.
    """

    def __init__(self, slave: Slave, extra=()):
        self.slave = slave
        self._vin = slave.vrs(["hinge_fx", "hinge_fy"])
        self.extra = list(extra)
        self._vout = slave.vrs(_MOTION + _COMPLIANCE + self.extra)
        self.last = {}
        self.steps = 0

    def save(self):
        return self.slave.get_state()

    def restore(self, state):
        self.slave.set_state(state)

    def free(self, state):
        self.slave.free_state(state)

    def step(self, t, h, lam):
        self.slave.set_real(self._vin, lam)
        self.slave.do_step(t, h)
        self.steps += 1
        o = self.slave.get_real(self._vout)
        self._out = o
        return o[0:2], o[2:4], o[4:8].reshape(2, 2), o[8:12].reshape(2, 2)

    def read_extra(self) -> dict:
        o = self._out[12:]
        return dict(zip(self.extra, o))

    def motion(self):
        o = self.slave.get_real(self._vout[:4])
        return o[0:2], o[2:4]
