"""The summary figure of one run (``summary.png``): hull surge, hull pitch, top tension and the wave
elevation, each as a time history beside its PSD, every axis with its unit. ``tlp-cosim run`` writes
it; ``tlp-cosim plot DIR`` draws it again from a result folder.

The PSD is Welch's over the record after the sea's ramp (a dotted line marks it), with segments of eight
slowest periods but at most half the record (``orchestrator.analysis.response_statistics.psd_segment``),
named in its legend; a record shorter than two slowest periods after the ramp (a run that stopped
early) gets none, and the figure says so. Free vibration has no wave panel. Forces in MN.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from orchestrator.analysis.response_statistics import psd_segment, welch_psd

__all__ = ["PANELS", "plot_summary", "plot_tendon_loads"]


def tidy(fig) -> None:
    """The rules every figure of the tool keeps (tests/test_figures.py): a panel without data is left out,
    a linear axis shows its numbers as they are (no offset such as "+5.33e1", no x 1e7), and each panel
    with lines has a legend."""
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        if not (ax.lines or ax.collections or ax.images or ax.patches):
            ax.set_visible(False)
            continue
        for axis, scale in (("x", ax.get_xscale()), ("y", ax.get_yscale())):
            if scale == "linear":
                ax.ticklabel_format(axis=axis, useOffset=False, style="plain")
        if ax.lines and ax.get_legend() is None:
            ax.legend(fontsize=7, loc="best")


def _save(fig, path: Path, title: str) -> Path:
    import matplotlib.pyplot as plt
    fig.suptitle(title, fontsize=10)
    tidy(fig)
    fig.tight_layout()
    path = Path(path)
    from orchestrator.app.atomic import save_figure
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return path

# column (None: the tendon's probe column), label, unit, scale for display
PANELS = (("hull_surge_m", "hull surge", "m", 1.0), ("hull_pitch_rad", "hull pitch", "rad", 1.0),
          ("top_tension_N", "top tension", "MN", 1e-6), ("eta_m", "wave elevation at y = 0", "m", 1.0))


def plot_summary(ts, path: Path, title: str, start_s: float = 0.0, slowest_period_s: float = 0.0,
                 slack_margin_N: float | None = None) -> Path:
    """Draw the summary of the DataFrame ``ts`` (indexed by ``time_s``) into ``path``; the PSDs use the
    record from ``start_s`` [s]. ``slack_margin_N``: a line where the tension would be slack."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = ts.index.to_numpy(float)
    fig, ax = plt.subplots(len(PANELS), 2, figsize=(11, 9.5), gridspec_kw={"width_ratios": [1.7, 1]})
    sel = t >= start_s
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    for i, (col, label, unit, scale) in enumerate(PANELS):
        x = ts[col].to_numpy(float) if col in ts else None
        if x is None or (col == "eta_m" and not np.any(x)):       # no sea (free vibration): no panel
            ax[i, 0].set_visible(False)
            ax[i, 1].set_visible(False)
            continue
        ax[i, 0].plot(t, x * scale, lw=0.7, label=label)
        ax[i, 0].set_ylabel(f"{label} [{unit}]")
        ax[i, 0].set_xlabel("time [s]", fontsize=8)
        ax[i, 0].grid(alpha=0.3)
        if col == "top_tension_N" and slack_margin_N is not None and x.min() < 0.25 * abs(x.mean()):
            # drawn only when the tension comes near it: else it squashes the axis
            ax[i, 0].axhline(slack_margin_N * scale, color="r", lw=0.8, ls="--", label="slack")
        if start_s > 0:
            ax[i, 0].axvline(start_s, color="0.5", lw=0.6, ls=":", label="end of the sea's ramp (PSD from here)")
        window = float(t[sel][-1] - t[sel][0]) if np.count_nonzero(sel) >= 2 else 0.0
        if np.count_nonzero(sel) >= 16 and np.std(x[sel]) > 0 and window >= 2 * slowest_period_s:
            # at most half the record: one Hann segment would weigh its middle only, three overlapping
            # ones weigh it evenly but for its ends
            p = welch_psd(x[sel], dt, min(psd_segment(window, slowest_period_s), window / 2))
            S = p.S * scale ** 2
            ax[i, 1].semilogy(p.f, np.maximum(S, 1e-300), lw=0.8, label=f"Welch, {p.segment_s:.0f} s segments")
            ax[i, 1].set_xlim(0, min(1.0, p.f[-1]))
            ax[i, 1].set_ylim(S.max() * 1e-8, S.max() * 3)
            ax[i, 1].set_ylabel(f"PSD [{unit}$^2$/Hz]")
            ax[i, 1].set_xlabel("frequency [Hz]", fontsize=8)
            ax[i, 1].grid(alpha=0.3, which="both")
        elif i == 0:
            # a record too short (a run that stopped early) gives no PSD worth reading: said, not drawn
            ax[i, 0].set_title(f"no PSDs: {window:.0f} s of record for them, under two slowest periods "
                               f"({2 * slowest_period_s:.0f} s)", fontsize=8)
    return _save(fig, path, title)


def plot_tendon_loads(ds, path: Path, title: str) -> Path:
    """The loads along the tendon from a run's dataset (``orchestrator.app.result_dataset``): the
    envelopes of the effective tension and of the bending moment against the height, and the fatigue
    damage per year at each node (``tendon_loads.png``)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    h = ds.tendon_height_m.mean("shape_time_s").values
    fig, ax = plt.subplots(1, 3, figsize=(12, 5.5), sharey=True)
    te_min, te_max = ds.tendon_effective_tension_min_N.values, ds.tendon_effective_tension_max_N.values
    ax[0].fill_betweenx(h, te_min * 1e-6, te_max * 1e-6, alpha=0.3, label="min to max")
    ax[0].plot(ds.tendon_effective_tension_N.mean("shape_time_s").values * 1e-6, h, lw=1, label="mean")
    ax[0].set_xlabel("effective tension [MN]")
    ax[0].set_ylabel("height above the sea floor [m]")
    m_min, m_max = ds.tendon_bending_moment_min_Nm.values, ds.tendon_bending_moment_max_Nm.values
    ax[1].fill_betweenx(h, m_min * 1e-3, m_max * 1e-3, alpha=0.3, color="C1", label="min to max")
    ax[1].plot(ds.tendon_bending_moment_std_Nm.values * 1e-3, h, lw=1, color="C1", ls="--", label="std")
    ax[1].set_xlabel("bending moment [kN m]")
    fy = ds.attrs.get("scenario_tendon_yield_stress")
    area = ds.attrs.get("tendon_steel_area_m2")
    if fy and area:
        util = float(np.mean(ds.tendon_effective_tension_N.values)) / area / fy
        ax[0].set_title(f"mean axial stress {util * fy / 1e6:.0f} MPa: {util:.2g} x the yield stress "
                        f"({fy / 1e6:.0f} MPa)", fontsize=8)
    dmg = ds.tendon_fatigue_damage_per_year.values
    life = ds.attrs.get("fatigue_axial_life_years")
    ax[2].plot(dmg, h, lw=1, color="C3", label="worst fibre" + (f"; axial life {life:.3g} years" if life else ""))
    if dmg.min() > 0 and dmg.max() / dmg.min() > 100:       # a log axis only where the damage spans decades
        ax[2].set_xscale("log")
    ax[2].set_xlabel("fatigue damage per year [1/year] (Miner, DNV-RP-C203 D)")
    for a in ax:
        a.grid(alpha=0.3, which="both")
    ax[0].legend(fontsize=8)
    ax[1].legend(fontsize=8)
    return _save(fig, path, title)
