"""The coupling schemes, chosen by name from one registry (``SCHEMES``), each in a module of its own.

- ``newton-motion-force`` (``motion_force``): the hull takes the tendon top's
  motion, the tendon the hull's force; Newton on the force. The default.
- ``ijcsa`` (``ijcsa``): force/force with the interface Jacobian.
- ``explicit-hull-motion`` (``motion_force``): the motion/force exchange
  without correction.
- ``explicit-jacobi`` (``jacobi``): every FMU steps from the outputs at t_n,
  as generic FMI masters do, in the pairing of smaller loop gain
  (``explicit-jacobi-hull-motion`` or ``explicit-jacobi-tendon-motion``).
- ``auto``: :func:`choose_scheme`.

To add a scheme: a module here with a class on
:class:`~orchestrator.engine.coupling.base.CouplingAlgorithm` (``name``,
``options(run)``, ``_step_impl``), and one line in ``ALGORITHMS``.
"""
from __future__ import annotations

from orchestrator.engine.coupling.base import Body, CouplingAlgorithm, MotionBody, StepReport
from orchestrator.engine.coupling.ijcsa import Ijcsa
from orchestrator.engine.coupling.jacobi import (JACOBI, JACOBI_PAIRINGS, ExplicitJacobi, ExplicitJacobiTendonMotion,
                                                 choose_pairing)
from orchestrator.engine.coupling.motion_force import ExplicitMotionForce, MotionForceNewton

__all__ = ["Body", "MotionBody", "StepReport", "CouplingAlgorithm", "Ijcsa", "MotionForceNewton",
           "ExplicitMotionForce", "ExplicitJacobi", "ExplicitJacobiTendonMotion", "ALGORITHMS", "JACOBI",
           "JACOBI_SCHEMES", "SCHEMES", "make_algorithm", "scheme_class", "choose_scheme", "choose_pairing",
           "AUTO_SPRING_GAIN", "AUTO_EXPLICIT_GAIN"]

# the two-body algorithms
ALGORITHMS = {cls.name: cls for cls in (MotionForceNewton, Ijcsa, ExplicitMotionForce)}
JACOBI_SCHEMES = {cls.name: cls for cls in JACOBI_PAIRINGS.values()}
SCHEMES = ("auto", *ALGORITHMS, JACOBI, *JACOBI_SCHEMES)

AUTO_SPRING_GAIN = 100.0
AUTO_EXPLICIT_GAIN = 0.05
"""Below this loop gain of the explicit tendon-motion pairing, ``auto`` gives the spring under a heavy hull
that exchange rather than ``ijcsa``: the paper's cases measure 3e-5 and 7e-6 at 0.05 s, and there it is
up to 15 times more accurate than ijcsa and 1.5 times faster (docs/coupling.md)."""


def scheme_class(name: str):
    """The class of scheme ``name`` (not ``auto`` nor ``explicit-jacobi``: resolve them with
    :func:`choose_scheme` or :func:`choose_pairing` first)."""
    if name in JACOBI_SCHEMES:
        return JACOBI_SCHEMES[name]
    if name == JACOBI:
        raise ValueError(f"{JACOBI!r} is resolved to one of {', '.join(JACOBI_SCHEMES)} by choose_pairing")
    try:
        return ALGORITHMS[name]
    except KeyError:
        raise ValueError(f"unknown coupling scheme {name!r}: choose one of {', '.join(SCHEMES)}") from None


def make_algorithm(name: str, a: Body, b: Body, lam0, **options) -> CouplingAlgorithm:
    cls = scheme_class(name)
    if getattr(cls, "whole_system", False):
        raise ValueError(f"{name!r} steps the whole system, not two bodies: run it through CoSimulation")
    return cls(a, b, lam0, **options)


def choose_scheme(requested: str, tendon_model: str, hull_mass: float, tendon_length: float, tension: float,
                  step: float, tendon_motion_gain=None) -> str:
    """The scheme a run uses. ``auto``: the motion/force Newton, except for the massless spring under
    a hull heavy enough that the Newton's loop gain M L / (T H^2) [-] exceeds ``AUTO_SPRING_GAIN``
    (``hull_mass`` M: the hull's lateral mass at the hinge, added mass included). That gain is the
    hull's inertial step impedance M/H [kg/s] times the massless link's velocity compliance L/(T H)
    [s/kg]; the hull's impedance is an approximate Newton matrix, which such a gain amplifies past
    convergence. Such a spring gets the explicit exchange in which the tendon follows the hull where
    that pairing's loop gain (``tendon_motion_gain()``, called only then: it probes the FMUs) is below
    ``AUTO_EXPLICIT_GAIN``, else the force/force scheme ``ijcsa``, whose gap equation is dominated by
    the spring's own compliance, which is exact (docs/coupling.md, "What auto picks"). A light free
    hull, in turn, spins under force/force coupling. ``tension`` [N] is the static top tension, which
    the engine takes from the hull FMU."""
    if requested == JACOBI:
        raise ValueError(f"{JACOBI!r} needs the explicit loop gains: resolve it with choose_pairing")
    if requested != "auto":
        scheme_class(requested)
        return requested
    if tendon_model == "spring" and loop_gain(hull_mass, tendon_length, tension, step) > AUTO_SPRING_GAIN:
        if tendon_motion_gain is not None and tendon_motion_gain() < AUTO_EXPLICIT_GAIN:
            return JACOBI_PAIRINGS["tendon-motion"].name
        return Ijcsa.name
    return MotionForceNewton.name


def loop_gain(hull_mass: float, tendon_length: float, tension: float, step: float) -> float:
    """M L / (T H^2) [-]: see :func:`choose_scheme`."""
    return hull_mass * tendon_length / (max(tension, 1e-9) * step * step)
