"""Figures of a reproduction, with matplotlib (Agg backend: no display needed).

Like the paper's Figs. 5-15: time histories of hull surge, hull pitch and
tendon surge at the probe height, each beside its PSD; spring-vs-beam
overlays on the same sea; the tendon's deflected shape at chosen instants.
Every axis carries its unit.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["QUANTITIES", "EXTRA_PANELS", "plot_run", "plot_overlay", "plot_shapes", "plot_modes", "plot_exceedance"]

# column, axis label, unit
QUANTITIES = [("hull_surge_m", "hull surge", "m"), ("hull_pitch_rad", "hull pitch", "rad"),
              ("tendon_surge_282m_m", "tendon surge at 282 m", "m")]
# drawn below them in each run's figure
EXTRA_PANELS = [("top_tension_N", "top tension", "N"), ("eta_m", "wave elevation at y = 0", "m")]


def _save(fig, path: Path) -> Path:
    from orchestrator.app.atomic import save_figure
    from orchestrator.app.run_figure import tidy
    tidy(fig)
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def plot_run(title: str, t, series: dict, psds: dict, path: Path, f_max: float = 1.0, marks: dict | None = None) -> Path:
    """One row per quantity of ``QUANTITIES`` (surge, pitch, tendon surge at 282 m) and of ``EXTRA_PANELS``
    present in ``series`` (top tension, wave elevation): time history on the left, PSD on the right (a
    quantity without a PSD in ``psds``, a calm sea's elevation, has its time history only). ``marks``
    maps a column to frequencies [Hz] drawn as dashed lines (e.g. natural frequencies)."""
    # a calm sea's elevation (free vibration) is all zeros: no panel for it
    rows = list(QUANTITIES) + [q for q in EXTRA_PANELS if q[0] in series and np.any(np.asarray(series[q[0]]))]
    fig, ax = plt.subplots(len(rows), 2, figsize=(11, 2.7 * len(rows)), gridspec_kw={"width_ratios": [1.6, 1]},
                           squeeze=False)
    for i, (col, label, unit) in enumerate(rows):
        scale = 1e-6 if unit == "N" else 1.0
        unit = "MN" if unit == "N" else unit
        ax[i, 0].plot(t, np.asarray(series[col]) * scale, lw=0.7, label=label)
        ax[i, 0].set_ylabel(f"{label} [{unit}]")
        ax[i, 0].set_xlabel("time [s]", fontsize=8)
        ax[i, 0].grid(alpha=0.3)
        if col not in psds:
            continue
        p = psds[col]
        sel = p.f <= f_max
        ax[i, 1].semilogy(p.f[sel], np.maximum(p.S[sel] * scale ** 2, 1e-30), lw=0.8,
                          label=f"Welch, {p.segment_s:g} s segments")
        ax[i, 1].set_ylabel(f"PSD [{unit}$^2$/Hz]")
        ax[i, 1].set_xlabel("frequency [Hz]", fontsize=8)
        ax[i, 1].grid(alpha=0.3, which="both")
        for k, f in enumerate(f for f in (marks or {}).get(col, []) if f <= f_max):
            ax[i, 1].axvline(f, color="C3", ls="--", lw=0.8, label="natural frequencies" if k == 0 else "_")
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def plot_overlay(title: str, runs: dict, psds: dict, path: Path, f_max: float = 1.0) -> Path:
    """Hull surge of several runs (e.g. beam and spring tendon on the same sea): time and PSD."""
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8), gridspec_kw={"width_ratios": [1.6, 1]})
    for k, (label, (t, y)) in enumerate(runs.items()):
        ax[0].plot(t, y, lw=0.7, label=label, color=f"C{k}")
        p = psds[label]
        sel = p.f <= f_max
        ax[1].semilogy(p.f[sel], np.maximum(p.S[sel], 1e-30), lw=0.8, label=label, color=f"C{k}")
    ax[0].set_xlabel("time [s]")
    ax[0].set_ylabel("hull surge [m]")
    ax[1].set_xlabel("frequency [Hz]")
    ax[1].set_ylabel("PSD [m$^2$/Hz]")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def _finish_height_plot(fig, ax, xlabel, title, path):
    ax.set_xlabel(xlabel)
    ax.set_ylabel("height above the sea floor [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def plot_shapes(title: str, shapes: dict, path: Path) -> Path:
    """The tendon's lateral displacement [m] against height [m], one line per instant [s]."""
    fig, ax = plt.subplots(figsize=(5, 7))
    for t, (height, lateral) in shapes.items():
        ax.plot(lateral, height, marker=".", ms=3, lw=0.9, label=f"t = {t:g} s")
    return _finish_height_plot(fig, ax, "lateral displacement [m]", title, path)


def plot_modes(title: str, analysis, path: Path, n: int = 4) -> Path:
    """The first ``n`` mode shapes of the tendon (lateral displacement, scaled to 1) against height."""
    fig, ax = plt.subplots(figsize=(6, 6))
    h = np.asarray(analysis.heights)
    for m in analysis.modes[:n]:
        ax.plot(np.concatenate([[0.0], m.shape]), np.concatenate([[0.0], h]), lw=1.0,
                label=f"{m.frequency_hz:.4f} Hz ({m.label})")
    return _finish_height_plot(fig, ax, "lateral displacement [-] (largest = 1)", title, path)


def plot_exceedance(title: str, panels: list, path: Path) -> Path:
    """One panel per extreme: the empirical exceedance probability of the block maxima (Weibull
    plotting positions i / (n + 1), censored blocks left out) against each fitted law's, on a log
    scale. ``panels`` holds (name, sign, unit, samples, estimates) as in
    ``orchestrator.campaigns.ensemble._exceedance_figures``; a minimum's axis is the response itself,
    with the probability of falling below."""
    from orchestrator.analysis.extreme_estimates import exceedance_laws
    fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4.2), squeeze=False)
    for ax, (name, sign, unit, samples, est) in zip(axes[0], panels):
        b = []
        for s in samples:
            v = list(s["blocks"])
            if s["blocks_censored_last"] and v:
                v = v[:-1]
            b.extend(v)
        b = np.sort(np.asarray(b, float))
        if b.size:
            p = 1.0 - np.arange(1, b.size + 1) / (b.size + 1)
            scale, shown = (1e-6, "MN") if unit == "N" else (1.0, unit)      # forces in MN, as everywhere
            ax.semilogy(sign * b * scale, p, "k.", ms=4, label=f"{b.size} block maxima")
            span = np.ptp(b) or abs(b[0]) or 1.0
            x = np.linspace(b[0] - 0.2 * span, b[-1] + 0.6 * span, 400)
            for label, prob in exceedance_laws(est, float(est["block_s"]), x).items():
                ax.semilogy(sign * x * scale, prob, lw=1.2, label=label)
        else:
            shown = "MN" if unit == "N" else unit
        ax.set_ylim(max(1e-4, 0.3 / max(b.size, 1)), 1.0)
        what = {"surge_max": "largest hull surge", "tension_max": "largest top tension",
                "tension_min": "least top tension"}.get(name, name.replace("_", " "))
        ax.set_xlabel(f"{what} in {est['block_s']:g} s [{shown}]")
        ax.set_ylabel("probability of exceeding [-]" if sign > 0 else "probability of falling below [-]")
        ax.grid(alpha=0.3, which="both")
        if b.size:
            ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)
