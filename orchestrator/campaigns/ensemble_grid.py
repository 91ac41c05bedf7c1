"""The grid of an ensemble: its realisations (a base scenario with a seed, an Hs and a peak period),
parsed from the command line's lists and refused where its points would be the same run.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["MAX_REALISATIONS", "Realisation", "parse_list", "expand"]

MAX_REALISATIONS = 10000
"""Realisations of one ensemble, checked before any is expanded (10000 three-hour runs are about
four CPU-years of this machine)."""


@dataclass
class Realisation:
    tag: str
    scenario: object      # a resolved Scenario

    @property
    def folder(self) -> str:
        """``runs/<folder>``: the tag and the hash of every resolved setting (``Scenario.identity``), so
        that a rerun with another duration, step, forcing or node count never takes an old result
        for its own."""
        return f"{self.tag}-{self.scenario.identity()[:12]}"

    @property
    def key(self) -> dict:
        w = self.scenario["waves"]
        return {"Hs_m": float(w["Hs"]), "Tp_s": float(w["Tp"]), "seed": int(w["seed"])}


def parse_list(text: str, kind=float, name: str = "list") -> list:
    """``"1-4,7"`` -> [1, 2, 3, 4, 7] for integers; ``"6,9"`` -> [6.0, 9.0] for floats. ``name`` (the
    option) names the list in errors; at most :data:`MAX_REALISATIONS` items, counted before any
    range is expanded."""
    out, count = [], 0
    what = "an integer" if kind is int else "a number"
    for part in str(text).split(","):
        part = part.strip()
        if not part:
            continue
        if kind is int and "-" in part[1:]:
            a, b = part[0] + part[1:].split("-", 1)[0], part[1:].split("-", 1)[1]
            try:
                a, b = int(a), int(b)
            except ValueError:
                raise ValueError(f"{name} {text!r}: range {part!r} is not two integers a-b") from None
            if b < a:
                raise ValueError(f"{name} {text!r}: range {part!r}: the end is below the start")
            count += b - a + 1
            if count > MAX_REALISATIONS:
                break
            out.extend(range(a, b + 1))
        else:
            try:
                v = kind(part)
            except ValueError:
                raise ValueError(f"{name} {text!r}: {part!r} is not {what}") from None
            if isinstance(v, float) and not math.isfinite(v):
                raise ValueError(f"{name} {text!r}: {part!r} is not finite")
            count += 1
            out.append(v)
        if count > MAX_REALISATIONS:
            break
    if count > MAX_REALISATIONS:
        raise ValueError(f"{name} {text!r}: more than {MAX_REALISATIONS} values")
    if not out:
        raise ValueError(f"{name} {text!r}: empty list")
    return out


def expand(base, seeds, hs_list=None, tp_list=None) -> list[Realisation]:
    """Every combination of seed, Hs and Tp on the base scenario (None: the base's value)."""
    kind = base["waves"]["spectrum"]
    if hs_list and kind in ("table", "series"):
        raise ValueError(f"--hs {','.join(f'{h:g}' for h in hs_list)}: waves.spectrum = {kind} takes its Hs from its "
                         f"{'spectrum_table' if kind == 'table' else 'elevation_series'}, so every Hs would be the "
                         f"same runs")
    if tp_list and kind in ("pierson-moskowitz", "table", "series"):
        raise ValueError(f"--tp {','.join(f'{t:g}' for t in tp_list)}: waves.spectrum = {kind} does not take a peak "
                         f"period (use spectrum = jonswap)")
    from fmus.waves.sea_parameters import SPECTRUM_READS
    free = base["run"]["forcing"] == "none"
    if len(seeds) > 1 and (free or "seed" not in SPECTRUM_READS[kind]):
        why = ("run.forcing = none applies no sea" if free else
               f"waves.spectrum = {kind} has no random phases")
        raise ValueError(f"--seeds: {why}, so every seed would be the same run (give one seed)")
    if free and (hs_list and len(hs_list) > 1 or tp_list and len(tp_list) > 1):
        raise ValueError("--hs/--tp: run.forcing = none applies no sea, so every sea state would be the same run")
    hs_list = hs_list or [base["waves"]["Hs"]]
    tp_list = tp_list or [base["waves"]["Tp"]]
    n = len(hs_list) * len(tp_list) * len(seeds)
    if n > MAX_REALISATIONS:
        raise ValueError(f"the grid has {n} realisations ({len(seeds)} seeds x {len(hs_list)} Hs x {len(tp_list)} "
                         f"Tp): at most {MAX_REALISATIONS}")
    out = []
    for hs in hs_list:
        for tp in tp_list:
            for s in seeds:
                sc = base.with_overrides({"waves": {"Hs": float(hs), "Tp": float(tp), "seed": int(s)}})
                tag = f"{base.name}_{sc['tendon']['model']}_hs{hs:g}_tp{tp:g}_seed{s}"
                out.append(Realisation(tag, sc))
    tags = [r.tag for r in out]
    if len(set(tags)) != len(tags):
        raise ValueError("the grid repeats a realisation (a seed, Hs or Tp given twice)")
    return out
