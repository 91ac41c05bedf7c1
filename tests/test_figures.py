"""Every figure the tool draws, read back through its matplotlib objects: each panel has a unit on both
axes, a legend that names every line, no offset notation (the free vibration's top tension read
"+5.33e1"), forces in MN, and no empty panel (the free vibration's wave PSD and all-zero elevation)."""
import re

import numpy as np
import pytest

import orchestrator as tlp

UNIT = re.compile(r"\[[^\]]+\]")


def problems(fig) -> list[str]:
    """What a reader would have to decode in ``fig``: one line per fault."""
    out = []
    fig.canvas.draw()
    for k, ax in enumerate(fig.axes):
        if not ax.get_visible():
            continue
        where = f"panel {k} ({ax.get_ylabel() or ax.get_title()!r})"
        lines = [ln for ln in ax.get_lines() if np.size(ln.get_xdata())]
        if not (lines or ax.collections or ax.patches or ax.images):
            out.append(f"{where}: empty")
            continue
        shared = [o for o in fig.axes if o is not ax and ax.get_shared_y_axes().joined(ax, o) and o.get_ylabel()]
        for name, label in (("x", ax.get_xlabel()), ("y", ax.get_ylabel() or (shared[0].get_ylabel() if shared else ""))):
            if not UNIT.search(label):
                out.append(f"{where}: {name} label {label!r} has no [unit]")
            if re.search(r"\[N\]|\[N m\]$", label):
                out.append(f"{where}: force in N ({label!r}), not MN")
        for axis in (ax.xaxis, ax.yaxis):
            if axis.get_offset_text().get_text():
                out.append(f"{where}: offset notation {axis.get_offset_text().get_text()!r}")
        legend = ax.get_legend()
        shown = {t.get_text() for t in legend.get_texts()} if legend else set()
        for ln in lines:
            if ln.get_label().startswith("_") and ln.get_label() != "_":
                out.append(f"{where}: a line without a label")
            elif not ln.get_label().startswith("_") and ln.get_label() not in shown:
                out.append(f"{where}: line {ln.get_label()!r} not in a legend")
    return out


@pytest.fixture
def drawn(monkeypatch):
    """The figures saved while the test runs (they are still written)."""
    from orchestrator.app import atomic
    figs = []
    save = atomic.save_figure

    def keep(fig, path, **kw):
        figs.append((str(path), fig))
        return save(fig, path, **kw)
    monkeypatch.setattr(atomic, "save_figure", keep)
    return figs


def test_a_runs_figures_read_without_decoding(drawn, fmu_dir, tmp_path):
    tlp.run("case1", tmp_path / "sea", fmu_dir=fmu_dir, run={"duration": 60.0, "shape_interval": 0.5})
    tlp.run("case1", tmp_path / "free", fmu_dir=fmu_dir, run={"duration": 60.0, "forcing": "none",
                                                             "initial_offset": 2.0})
    names = sorted(p.rsplit("/", 1)[-1] for p, _ in drawn)
    assert names == ["summary.png", "summary.png", "tendon_loads.png"]
    for path, fig in drawn:
        assert problems(fig) == [], path
    free = next(fig for p, fig in drawn if "free" in p)
    ylabels = [ax.get_ylabel() for ax in free.axes if ax.get_visible()]
    assert not any("wave elevation" in y for y in ylabels)          # no sea: no wave panels
    loads = next(fig for p, fig in drawn if p.endswith("tendon_loads.png"))
    assert "x the yield stress" in loads.axes[0].get_title()         # the utilisation is shown


def test_a_stopped_runs_figure_says_why_it_has_no_psd(drawn):
    import pandas as pd

    from orchestrator.app.run_figure import plot_summary
    t = np.arange(0.0, 30.0, 0.1)
    ts = pd.DataFrame({"hull_surge_m": np.sin(t), "hull_pitch_rad": 1e-3 * np.sin(t),
                       "top_tension_N": 5.33e7 + 1e4 * np.sin(t), "eta_m": np.sin(2 * t)},
                      index=pd.Index(t, name="time_s"))
    plot_summary(ts, "/tmp/tlp-stopped.png", "case1: failed at t = 30 s", start_s=20.0, slowest_period_s=24.0)
    (_, fig), = drawn
    assert problems(fig) == []
    assert "no PSDs: 10 s of record for them, under two slowest periods (48 s)" in fig.axes[0].get_title()


def test_the_ensembles_and_the_reports_figures_read_without_decoding(drawn, tmp_path):
    from orchestrator.campaigns.ensemble import _exceedance_figures, ensemble_statistics
    from orchestrator.campaigns.figures import plot_run
    from orchestrator.analysis.response_statistics import welch_psd
    import test_ensemble_statistics as helpers
    rng = np.random.default_rng(2)
    analysis = {"transient_s": 20.0, "block_s": 60.0, "version": 0}
    rows = [helpers._row(tmp_path, i, np.convolve(rng.normal(size=1201), np.ones(10) / 3, "same"), False, analysis)
            for i in range(8)]
    ens = ensemble_statistics(rows, 580.0)
    _exceedance_figures(rows, ens, tmp_path)
    t = np.arange(0.0, 300.0, 0.1)
    series = {"hull_surge_m": np.exp(-t / 100) * np.cos(0.3 * t), "hull_pitch_rad": 1e-3 * np.cos(t),
              "tendon_surge_282m_m": 0.5 * np.cos(0.3 * t), "top_tension_N": 5.33e7 + 1e3 * np.cos(t),
              "eta_m": np.zeros_like(t)}
    psds = {k: welch_psd(v, 0.1, 100.0) for k, v in series.items() if k != "eta_m"}
    plot_run("case1 free vibration", t, series, psds, tmp_path / "run.png", marks={"hull_surge_m": [0.05]})
    assert len(drawn) == 2
    for path, fig in drawn:
        assert problems(fig) == [], path
    title = drawn[0][1]._suptitle.get_text()
    assert "tp0" not in title and "Tp of the spectrum's own peak" in title
    assert not any("wave elevation" in ax.get_ylabel() for ax in drawn[1][1].axes if ax.get_visible())
    maxima = [ln.get_label() for ln in drawn[0][1].axes[0].get_lines()]
    assert any(lab.endswith("block maxima") for lab in maxima) and len(maxima) >= 2     # data and a fitted law
