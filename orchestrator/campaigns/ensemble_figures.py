"""The figures of an ensemble: per sea state, the exceedance probability of the block maxima against
each fitted law.
"""
from __future__ import annotations

from pathlib import Path

from orchestrator.campaigns.ensemble_rows import EXTREMES

def _exceedance_figures(rows: list[dict], ens: list[dict], folder: Path) -> list[Path]:
    """Per sea state, the exceedance probability of the block maxima of each extreme, empirical against
    each fitted law (``orchestrator.campaigns.figures.plot_exceedance``)."""
    from orchestrator.campaigns.figures import plot_exceedance
    paths = []
    for g in ens:
        key = (g["case"], g["tendon"], g["Hs_m"], g["Tp_s"])
        state = [r for r in rows if (r["case"], r["tendon"], r["Hs_m"], r["Tp_s"]) == key and r.get("extremes")]
        panels = []
        for name, _col, sign, unit in EXTREMES:
            samples = [r["extremes"][name] for r in state if name in r["extremes"]]
            est = g.get("_estimates", {}).get(name)
            if samples and est:
                panels.append((name, sign, unit, samples, est))
        if panels:
            tag = f"{g['case']}_{g['tendon']}_hs{g['Hs_m']:g}_tp{g['Tp_s']:g}"
            tp = f"Tp {g['Tp_s']:g} s" if g["Tp_s"] else "Tp of the spectrum's own peak"
            title = (f"{g['case']}, {g['tendon']} tendon, Hs {g['Hs_m']:g} m, {tp}: block maxima of the "
                     "realisations against each fitted law")
            paths.append(plot_exceedance(title, panels, folder / f"exceedance_{tag}.png"))
    return paths
