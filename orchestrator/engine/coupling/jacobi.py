"""``explicit-jacobi``: the fixed-step exchange of generic FMI masters (libcosim's fixed-step algorithm,
fmpy's SSP runner), run by our master to show what other tools get.

Every connected input takes its source's output at t_n, before anything
steps; then every FMU steps from t_n to t_n + H. Not a two-body algorithm
but a way of stepping the whole system: the links come from ``system.toml``
with the hinge pair included, in one of two pairings:

- ``explicit-jacobi-hull-motion``: the hull follows, over the step, the
  hinge state the tendon had at t_n; the tendon holds the hull's reaction
  of t_n. Stable for a light hull at a small step.
- ``explicit-jacobi-tendon-motion``: the tendon's top follows the hull's
  surge and the hull takes the tendon's lateral force (hull
  ``lateral_force_input``, tendon ``top_motion_input``); the hull's height
  follows the tendon's, the tendon takes the hull's tension; every FMU (the
  waves' too, for the bodies' positions) extrapolates its inputs across the
  step (``extrapolate_inputs``).
  Stable for a heavy hull.

``explicit-jacobi`` picks the one whose loop gain is the smaller
(``choose_pairing``, gains from ``orchestrator/engine/initialise.py``,
``explicit_loop_gains``; docs/coupling.md).
"""
from __future__ import annotations

import time

__all__ = ["ExplicitJacobi", "ExplicitJacobiTendonMotion", "JACOBI", "JACOBI_PAIRINGS", "choose_pairing"]

JACOBI = "explicit-jacobi"


class ExplicitJacobi:
    name = "explicit-jacobi-hull-motion"
    pairing = "hull-motion"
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


class ExplicitJacobiTendonMotion(ExplicitJacobi):
    name = "explicit-jacobi-tendon-motion"
    pairing = "tendon-motion"
    hull_takes_motion = False


JACOBI_PAIRINGS = {cls.pairing: cls for cls in (ExplicitJacobi, ExplicitJacobiTendonMotion)}


def choose_pairing(gains: dict) -> str:
    """The scheme name of the pairing whose explicit loop gain [-] is the smaller (``gains``: {pairing:
    gain}, :func:`orchestrator.engine.initialise.explicit_loop_gains`)."""
    return JACOBI_PAIRINGS[min(gains, key=gains.get)].name
