"""Parameter checks and the errors that physics modules raise.

Every error names the parameter, the value and the allowed range, so that a
user who typed a wrong number in a TOML file or an FMI tool sees at once
which one and what would be accepted.
"""
from __future__ import annotations

import math

__all__ = ["ParameterError", "ModelAssumptionError", "ConvergenceError", "check_range", "check_choice", "check_int"]


class ParameterError(ValueError):
    """A parameter is outside the range for which the model is defined."""

    def __init__(self, name: str, value, allowed: str, unit: str = "", problem: str = "is out of range"):
        self.name, self.value, self.allowed, self.unit, self.problem = name, value, allowed, unit, problem
        u = f" {unit}" if unit else ""
        super().__init__(f"parameter {name} = {value!r}{u} {problem}: allowed {allowed}")

    def in_section(self, section: str) -> "ParameterError":
        """The same error, its name qualified by ``section`` (``length`` -> ``hull.length``)."""
        if "." in self.name:
            return self
        return ParameterError(f"{section}.{self.name}", self.value, self.allowed, self.unit, self.problem)


class ModelAssumptionError(RuntimeError):
    """A run left the region where the model holds (slack tendon, dry hull, ...).

    Carries the simulated time and a description of the place, so that a
    master can stop with a message a user can act on.
    """

    def __init__(self, message: str, time: float | None = None, where: str | None = None):
        self.time, self.where = time, where
        parts = []
        if time is not None:
            parts.append(f"t = {time:.6g} s")
        if where:
            parts.append(where)
        prefix = (", ".join(parts) + ": ") if parts else ""
        super().__init__(prefix + message)


def _fmt(x: float) -> str:
    return "inf" if math.isinf(x) else f"{x:g}"


def check_range(name: str, value: float, lo: float = -math.inf, hi: float = math.inf, *,
                lo_open: bool = False, hi_open: bool = False, unit: str = "") -> float:
    """Return ``float(value)`` if it lies in the interval, else raise :class:`ParameterError`.

    ``lo_open``/``hi_open`` make the bound strict. NaN is always refused.
    """
    try:
        if isinstance(value, (bool, str, bytes)):
            raise TypeError
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(name, value, "a real number", unit, problem="is not a number") from None
    ok_lo = v > lo if lo_open else v >= lo
    ok_hi = v < hi if hi_open else v <= hi
    if not (ok_lo and ok_hi) or math.isnan(v):
        left = "(" if lo_open or math.isinf(lo) else "["
        right = ")" if hi_open or math.isinf(hi) else "]"
        u = f" {unit}" if unit else ""
        raise ParameterError(name, value, f"{left}{_fmt(lo)}, {_fmt(hi)}{right}{u}", unit)
    return v


def check_int(name: str, value, lo: int, hi: int | None = None) -> int:
    """Return ``int(value)`` if it is an integer in ``[lo, hi]``, else raise."""
    allowed = f"an integer >= {lo}" if hi is None else f"an integer in [{lo}, {hi}]"
    try:
        if isinstance(value, (bool, str, bytes)) or not float(value).is_integer():
            raise TypeError
        v = int(value)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(name, value, allowed, problem="is not an integer") from None
    if v < lo or (hi is not None and v > hi):
        raise ParameterError(name, value, allowed)
    return v


def check_choice(name: str, value: str, choices) -> str:
    """Return ``value`` if it is one of ``choices``, else raise."""
    if value not in choices:
        raise ParameterError(name, value, "one of " + ", ".join(repr(c) for c in choices),
                             problem="is not a known choice")
    return value


class ConvergenceError(RuntimeError):
    """A solver inside a model (a Newton iteration) did not converge: not the model's range, the numerics'.

    Carries the time, the place and the size of the last update, so that a master can retry
    the step smaller or stop with a message that names the solver.
    """

    def __init__(self, message: str, time: float | None = None, where: str | None = None):
        self.time, self.where = time, where
        prefix = ", ".join(p for p in (f"t = {time:.6g} s" if time is not None else "", where or "") if p)
        super().__init__((prefix + ": " if prefix else "") + message)
