"""FMU-backed bodies for the coupling algorithms: the hull and the tendon seen through FMI only.

The variable names are the joint contract's (``fmus/common/hinge.py``), the one module of ``fmus``
the engine reads: names and units, no physics."""
from __future__ import annotations

import time

from fmus.common.hinge import COMPLIANCE, HINGE_END_STATE, HINGE_FORCE, HINGE_STATE, IMPEDANCE, REACTION
from orchestrator.engine.coupling import Body, MotionBody
from orchestrator.engine.slave import Slave

__all__ = ["FmuForceBody", "FmuMotionBody"]

_MOTION = list(HINGE_STATE)
_COMPLIANCE = list(COMPLIANCE)


class _FmuSide:
    """What both FMU bodies share: the slave, its ``extra`` outputs, and the state calls, each timed
    into ``self.time`` (the wall time spent in this FMU's calls [s])."""

    def __init__(self, slave: Slave, extra=()):
        self.slave = slave
        self.extra = list(extra)
        self._extra_port = slave.port(self.extra) if self.extra else None
        self.time = 0.0

    def save(self):
        t0 = time.perf_counter()
        st = self.slave.get_state()
        self.time += time.perf_counter() - t0
        return st

    def restore(self, state):
        t0 = time.perf_counter()
        self.slave.set_state(state)
        self.time += time.perf_counter() - t0

    def free(self, state):
        t0 = time.perf_counter()
        self.slave.free_state(state)
        self.time += time.perf_counter() - t0

    def read_extra(self) -> dict:
        """The ``extra`` outputs after the last step (read now: only when a row is recorded)."""
        t0 = time.perf_counter()
        out = dict(zip(self.extra, self._extra_port.read())) if self._extra_port else {}
        self.time += time.perf_counter() - t0
        return out


class FmuForceBody(_FmuSide, Body):
    """An FMU that takes the hinge force (``hinge_fx``, ``hinge_fy``) and gives the hinge motion and compliance.

    ``extra`` names further outputs read in the same ``getReal`` after each
    step (read with ``read_extra`` when a row is recorded).
    """

    def __init__(self, slave: Slave, extra=()):
        super().__init__(slave, extra)
        self._in = slave.port(list(HINGE_FORCE), write=True)
        self._iface = slave.port(_MOTION + _COMPLIANCE)
        self.steps = 0

    def step(self, t, h, lam):
        t0 = time.perf_counter()
        self._in.write(lam)
        self.slave.do_step(t, h)
        self.steps += 1
        o = self._iface.read().copy()
        self.time += time.perf_counter() - t0
        return o[0:2], o[2:4], o[4:8].reshape(2, 2), o[8:12].reshape(2, 2)


_IMPEDANCE = [n for n, *_ in IMPEDANCE]


class FmuMotionBody(_FmuSide, MotionBody):
    """The hull FMU in ``hinge_mode = prescribed``: hinge end state in, step-average force and impedance out."""

    def __init__(self, slave: Slave, extra=()):
        super().__init__(slave, extra)
        self._in = slave.port(list(HINGE_END_STATE), write=True)
        self._iface = slave.port(list(REACTION) + _IMPEDANCE)

    def step_motion(self, t, h, end_state):
        t0 = time.perf_counter()
        self._in.write(end_state)
        self.slave.do_step(t, h)
        o = self._iface.read().copy()
        self.time += time.perf_counter() - t0
        return o[0:2], o[2:10].reshape(2, 4)
