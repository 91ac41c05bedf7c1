"""``explicit-jacobi``: the fixed-step exchange of generic FMI masters (libcosim's fixed-step algorithm,
fmpy's SSP runner), run by our master to show what other tools get.

Every connected input takes its source's output at t_n, before anything
steps; then every FMU steps from t_n to t_n + H. The hull follows, over the
step, the hinge state the tendon had at t_n; the tendon holds the hull's
reaction of t_n. Not a two-body algorithm but a way of stepping the whole
system: the links come from ``system.toml`` with the hinge pair included.
"""
from __future__ import annotations

import time

__all__ = ["ExplicitJacobi"]


class ExplicitJacobi:
    name = "explicit-jacobi"
    whole_system = True
    hull_takes_motion = True
    residual_unit = ""
    residual_meaning = "none (explicit: no residual is formed)"

    @classmethod
    def options(cls, run: dict) -> dict:
        return {}

    def __init__(self, links: dict, order: list, timing: dict):
        """``links``: {(src, dst): (src slave, src refs, dst slave, dst refs)}; ``order``: (name, slave)
        pairs in the order they step; ``timing``: the run's book of wall time per FMU [s]."""
        self.links, self.order, self.timing = links, order, timing

    def step(self, t: float, h: float) -> None:
        clock = time.perf_counter
        c0 = clock()
        values = {k: s.get_real(sv) for k, (s, sv, d, dv) in self.links.items()}
        for k, (s, sv, d, dv) in self.links.items():
            d.set_real(dv, values[k])
        c = clock()
        self.timing["master"] += c - c0
        for name, slave in self.order:
            slave.do_step(t, h)
            c1 = clock()
            self.timing[name] += c1 - c
            c = c1
