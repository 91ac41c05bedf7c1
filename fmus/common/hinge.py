"""The joint contract: what the hull and the tendon exchange at the hinge, used by both bodies.

Sign conventions: x is the height above the sea floor, y the horizontal
position (surge, the wave direction). The force at the hinge is the force of
the hull on the tendon top, ``(fx, fy)``: ``fx`` > 0 pulls the top upward
(the top tension), ``fy`` acts in +y. The hull receives the opposite force.

A body that takes the force held over a macro step gives where the hinge is
at the step's end with the step compliance: how that end position and
velocity change with the force. A body that takes the hinge's end state
(the hull in ``hinge_mode = prescribed``) gives the step-average force with
the step impedance: how that force changes with the end state. The names of
these FMI variables are declared here once, with their units; the engine
reads the same names through FMI (``orchestrator/engine/bodies.py``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["StepCompliance", "HINGE_MODES", "HINGE_FORCE", "HINGE_STATE", "HINGE_END_STATE", "COMPLIANCE_POSITION",
           "COMPLIANCE_VELOCITY", "COMPLIANCE", "IMPEDANCE", "REACTION"]

_AXES = ("x", "y")

# the hull FMU's hinge_mode, an FMI Integer: the index here (fmus/hull/fmu_modes.py)
HINGE_MODES = ("prescribed", "free", "fixed")

# the force of the hull on the tendon top [N]
HINGE_FORCE = ("hinge_fx", "hinge_fy")
# the hinge's position [m] and velocity [m/s]
HINGE_STATE = ("hinge_x", "hinge_y", "hinge_vx", "hinge_vy")
# the prescribed end state of a step, the input of a motion-driven body
HINGE_END_STATE = tuple(n + "_end" for n in HINGE_STATE)
# the step-average force a motion-driven body gives [N]
REACTION = ("reaction_fx", "reaction_fy")
# (name, row, column, unit): d(end position)/d(force) [m/N] and d(end velocity)/d(force) [m/(N.s)]
COMPLIANCE_POSITION = tuple((f"d{a}_df{b}", i, j, "m/N") for i, a in enumerate(_AXES) for j, b in enumerate(_AXES))
COMPLIANCE_VELOCITY = tuple((f"dv{a}_df{b}", i, j, "m/(N.s)") for i, a in enumerate(_AXES)
                            for j, b in enumerate(_AXES))
COMPLIANCE = tuple(n for n, *_ in COMPLIANCE_POSITION + COMPLIANCE_VELOCITY)
# (name, row, column, unit): d(step-average force)/d(end state x, y, vx, vy)
IMPEDANCE = tuple((f"df{a}_d{b}", i, j, u) for i, a in enumerate(_AXES)
                  for j, (b, u) in enumerate((("x", "N/m"), ("y", "N/m"), ("vx", "N.s/m"), ("vy", "N.s/m"))))


@dataclass(frozen=True)
class StepCompliance:
    """d(top state at the step end) / d(top force held over the step), for the interface Jacobian.

    ``position[i, j]`` = d X_i / d f_j [m/N] and ``velocity[i, j]`` = d V_i / d f_j
    [m/(N s)], with i, j in (x, y): row 0 the top height, row 1 the top surge.
    """

    position: np.ndarray
    velocity: np.ndarray
