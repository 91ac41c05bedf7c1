"""Each model's parameters declared once, with unit, range, default and description.

As OpenFAST's Registry declares a module's data, a properties dataclass
declares each field with :func:`param`; from that one declaration come

- the checks of the physics object (:func:`check_declared`, in ``__post_init__``);
- the FMU's parameter variables and their documentation (:func:`declare_on`);
- the scenario's keys, defaults and checks (``orchestrator/app/scenario.py``);
- the monolithic reference's inputs (the same dataclass, from the scenario).

A parameter with ``choices`` (a name among a few) is an FMI Integer, its code the name's index in
``choices`` (0, 1, ...): every importer can set an Integer, where fmpy's SSP runner sets no String.
The physics takes either the name or the code (:meth:`Parameter.name_of`); a master sets the code
(:func:`fmi_values`).

A bound may name another field (``hi="outer_diameter"``): the inner
diameter is below the outer one, whatever the outer one is.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from fmus.common.checks import check_choice, check_int, check_range

__all__ = ["Parameter", "param", "declared", "check_declared", "declare_on", "defaults", "fmi_values",
           "choice_codes"]


@dataclass(frozen=True)
class Parameter:
    name: str
    default: object
    unit: str
    description: str
    kind: type = float                 # float, int, bool or str
    lo: float | str | None = None      # a number, or the name of another parameter
    hi: float | str | None = None
    lo_open: bool = False
    hi_open: bool = False
    fmi: bool = True                   # False: fixed when the FMU is built (a size), not an FMI parameter
    choices: tuple | None = None       # the allowed values of a str parameter

    def check(self, value, others=None, name: str | None = None):
        """``value`` if allowed, else :class:`~fmus.common.checks.ParameterError` naming it (as
        ``name``, default the parameter's own) with its range; ``others``: {name: value} of the
        parameters a bound refers to."""
        name = name or self.name

        def bound(b, default):
            if b is None:
                return default
            return float(others[b]) if isinstance(b, str) else b

        if self.kind is int:
            return check_int(name, value, int(bound(self.lo, 0)), None if self.hi is None else int(bound(self.hi, 0)))
        if self.kind is float:
            return check_range(name, value, bound(self.lo, -math.inf), bound(self.hi, math.inf),
                               lo_open=self.lo_open, hi_open=self.hi_open, unit=self.unit)
        if self.choices is not None:
            return check_choice(name, value, self.choices)
        return value

    def name_of(self, value) -> str:
        """The choice ``value`` names, given by its name or by its Integer code (the FMU's form)."""
        if isinstance(value, str):
            return check_choice(self.name, value, self.choices)
        return self.choices[check_int(self.name, value, 0, len(self.choices) - 1)]

    def code_of(self, value) -> int:
        """The Integer code (the index in ``choices``) of a choice given by name or code."""
        return self.choices.index(self.name_of(value))

    def describe(self) -> str:
        """The allowed range in words, for documentation."""
        if self.choices is not None:
            return "one of " + ", ".join(self.choices)
        if self.kind not in (int, float) or (self.lo is None and self.hi is None):
            return ""
        def text(b):
            return b if isinstance(b, str) else str(b) if self.kind is int else f"{b:g}"

        lo = "-inf" if self.lo is None else text(self.lo)
        hi = "inf" if self.hi is None else text(self.hi)
        return f"{'(' if self.lo_open or self.lo is None else '['}{lo}, {hi}{')' if self.hi_open or self.hi is None else ']'}"


def param(default, unit: str, description: str, lo=None, hi=None, *, lo_open: bool = False,
          hi_open: bool = False, kind: type | None = None, fmi: bool = True, choices: tuple | None = None):
    """A dataclass field declared as a model parameter."""
    kind = kind or type(default)
    return field(default=default, metadata={"parameter": dict(unit=unit, description=description, kind=kind, lo=lo,
                                                                hi=hi, lo_open=lo_open, hi_open=hi_open, fmi=fmi,
                                                                choices=choices)})


def declared(cls, fmi_only: bool = False) -> tuple[Parameter, ...]:
    """The parameters declared on dataclass ``cls`` (an instance works too), in field order."""
    out = []
    for f in fields(cls):
        meta = f.metadata.get("parameter")
        if meta is None or (fmi_only and not meta["fmi"]):
            continue
        out.append(Parameter(f.name, f.default, **meta))
    return tuple(out)


def defaults(cls, fmi_only: bool = True) -> dict:
    return {p.name: p.default for p in declared(cls, fmi_only)}


def check_declared(obj) -> None:
    """Check every declared parameter of ``obj``, in field order (``__post_init__``); a choice given by
    its Integer code (as an FMU holds it) is replaced by its name first (``obj`` may be frozen)."""
    for p in declared(obj):
        if p.choices is not None:
            object.__setattr__(obj, p.name, p.name_of(getattr(obj, p.name)))
    values = {f.name: getattr(obj, f.name) for f in fields(obj)}
    for p in declared(obj):
        p.check(values[p.name], values)


def choice_codes(p: Parameter) -> str:
    """The codes of a choice parameter in words: "0 median, 1 upper"."""
    return ", ".join(f"{i} {c}" for i, c in enumerate(p.choices))


def fmi_values(parameters, values: dict, prefix: str = "") -> dict:
    """``values`` as an FMU takes them: each choice among ``parameters`` (named ``prefix + name``) as its
    Integer code, every other value as given."""
    out = dict(values)
    for p in parameters:
        if p.choices is not None and prefix + p.name in out:
            out[prefix + p.name] = p.code_of(out[prefix + p.name])
    return out


def declare_on(slave, parameters, prefix: str = "", what: str = "") -> None:
    """Declare ``parameters`` on an FMU adapter (``TlpSlave.parameter``), named ``prefix + name``,
    with their defaults, units and descriptions (and the range, in the description)."""
    for p in parameters:
        if p.choices is not None:
            slave.parameter(prefix + p.name, p.code_of(p.default), p.unit,
                            what + p.description + f"; an Integer code: {choice_codes(p)}", int,
                            lo=0, hi=len(p.choices) - 1)
            continue
        rng = p.describe()
        slave.parameter(prefix + p.name, p.default, p.unit,
                        what + p.description + (f"; allowed {rng}" if rng else ""), p.kind, lo=p.lo, hi=p.hi)
