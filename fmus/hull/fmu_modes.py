"""How the hull FMU is driven: its hinge's causality and its initial pitch (FMU parameters, not hull
properties). Choices, so FMI Integer codes (``fmus/common/parameters.py``); the first is the default."""
from __future__ import annotations

from fmus.common.hinge import HINGE_MODES
from fmus.common.parameters import Parameter

__all__ = ["HULL_MODES", "HINGE_MODE", "PITCH_MODE"]

PITCH_MODE = Parameter("initial_pitch_mode", "equilibrium", "", "The initial pitch: equilibrium (the stable "
                       "static pitch about the initial hinge) or given (initial_pitch)", str,
                       choices=("equilibrium", "given"))
HINGE_MODE = Parameter("hinge_mode", "prescribed", "", "prescribed (default): hinge end state in, step-average "
                       "reaction and impedance out; free: hinge force in, hinge motion out; fixed: hinge held, "
                       "reaction out", str, choices=HINGE_MODES)
HULL_MODES = (PITCH_MODE, HINGE_MODE)
