"""Rates of sampled inputs, for extrapolating them across a macro step.

A co-simulation slave sees its inputs only at communication points. The
fluid accelerations it receives at t_n, with their backward difference
to t_{n-1}, give a second-order extrapolation over [t_n, t_n + H]; held
constant they would be first order. The history is part of the slave's
state: it must be saved and restored with it.
"""
from __future__ import annotations

import numpy as np

__all__ = ["InputHistory"]


class InputHistory:
    """The last sample (time and arrays) of some inputs, and the backward-difference rate to a new one."""

    def __init__(self):
        self.t = None
        self.values = None

    def rates(self, t: float, *arrays):
        """Backward-difference rates of ``arrays`` at time ``t`` (None when there is no earlier sample)."""
        if self.t is None or not t > self.t:
            return None
        dt = t - self.t
        return tuple((np.asarray(a) - b) / dt for a, b in zip(arrays, self.values))

    def record(self, t: float, *arrays):
        self.t = float(t)
        self.values = tuple(np.array(a, dtype=float) for a in arrays)

    def get_state(self):
        return None if self.t is None else (self.t, tuple(v.copy() for v in self.values))

    def set_state(self, st):
        if st is None:
            self.t, self.values = None, None
        else:
            self.t, self.values = st[0], tuple(np.array(v) for v in st[1])
