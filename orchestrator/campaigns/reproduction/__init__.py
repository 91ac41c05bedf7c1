"""``tlp-cosim reproduce``: run the paper's study, analyse it, draw its figures, and write a report that
sets our numbers beside the paper's claims (docs/reproduction.md lists them and how each is judged).

Every number in the report comes from the runs just made, the modal
analysis and the static equilibria; nothing is typed in but the paper's own
values and the thresholds by which a claim is judged, both data
(``paper.toml``) printed in the report. The rooms: ``analysis`` (what each
run and the model give), ``claims`` (the judgement), ``figures``,
``report`` (tables and the document).
"""
from __future__ import annotations

import time
from pathlib import Path


from fmus.hull.equilibrium import pitch_stiffness, stable_equilibrium
from fmus.hull.properties import ADDED_MASS_READINGS
from orchestrator.app.atomic import write_json
from orchestrator.campaigns.reproduction.analysis import (analyse_run, hull_to_tendon_inertia_load, pm_band,
                                                          upright_volume_factor)
from orchestrator.campaigns.reproduction.claims import evaluate_claims
from orchestrator.campaigns.reproduction.figures import draw_figures
from orchestrator.campaigns.reproduction.paper import JUDGE, PAPER
from orchestrator.campaigns.reproduction.report import mode_table, statistics_rows, write_report, write_statistics
from orchestrator.campaigns.study import load_study, run_study
from orchestrator.reference.modes import natural_modes

__all__ = ["reproduce", "PAPER", "JUDGE", "analyse_run", "pm_band", "hull_to_tendon_inertia_load",
           "upright_volume_factor", "evaluate_claims"]


def _modes_and_equilibria(st, cases):
    """The modes of each case with either tendon, and each case's static equilibrium."""
    modes, eq = {}, {}
    for case in cases:
        base = next(r.scenario for r in st.runs if r.scenario.name == case)
        for model in ("beam", "spring"):
            modes[(case, model)] = natural_modes(base.with_overrides({"tendon": {"model": model}}), n_modes=200)
        # every reading of the paper's M-bar (docs/model-decisions.md), for the claims' side-by-side values
        for reading in ADDED_MASS_READINGS:
            for model in ("beam", "spring"):
                modes[(case, f"{model}:{reading}")] = natural_modes(
                    base.with_overrides({"tendon": {"model": model}, "hull": {"added_mass": reading}}), n_modes=200)
        hp = base.hull_properties()
        e = stable_equilibrium(hp, base["tendon"]["length"])
        eq[case] = {"pitch_rad": e.pitch, "tension_N": e.tension, "pitch_stiffness_Nm_rad": e.stiffness,
                    "upright_stiffness_Nm_rad": pitch_stiffness(hp, base["tendon"]["length"]),
                    "upright_volume_factor": upright_volume_factor(hp, base["tendon"]["length"]),
                    "volume_factor": hp.volume_factor}
        if base["waves"]["current_profile"] != 0:
            # under a current: its equilibrium (the modes are taken about it), not the still water's
            m = modes[(case, "beam")]
            eq[case].update({"pitch_rad": m.equilibrium_pitch_rad, "tension_N": m.equilibrium_tension_N,
                             "under_current": True, "offset_m": m.equilibrium_offset_m})
    return modes, eq


def reproduce(out: Path, quick: bool = False, jobs: int | None = None, study: str = "paper", log=print,
              fmu_dir: str | Path | None = None) -> Path:
    """Run the study, analyse it and write ``out/report.md``, ``report.html``, ``results.json``,
    ``statistics.csv`` and ``figures/``; returns the report's path."""
    from orchestrator.app.ownership import claimed, legacy_manifest
    out = Path(out)
    how = f"{study}{' (quick)' if quick else ''}"
    with claimed(out, "reproduce", REPRODUCE_FILES, f"tlp-cosim reproduce {how}", log,
                 adopt=lambda f: legacy_manifest(f, "results.json", ("study", "claims", "settings"), "reproduce",
                                                 REPRODUCE_FILES), describe=f"study {how}"):
        return _reproduce(out, quick, jobs, study, log, fmu_dir)


REPRODUCE_FILES = ("report.md", "report.html", "results.json", "statistics.csv", "figures", "runs")
"""What a reproduction writes into its folder (its manifest lists them; orchestrator/app/ownership.py)."""


def _reproduce(out: Path, quick: bool, jobs, study: str, log, fmu_dir) -> Path:
    t_start = time.perf_counter()
    st = load_study(study, quick)
    settings = st.settings
    log(f"reproduce: {len(st.runs)} runs of study {st.name}{' (quick)' if quick else ''} into {out}")
    fmu_dirs = None
    if fmu_dir is not None:
        fmu_dirs = {(r.scenario["build"]["tendon_nodes"], r.scenario["build"]["hull_strips"]): Path(fmu_dir)
                    for r in st.runs}
    records = run_study(st, out, jobs, fmu_dirs=fmu_dirs, log=log)
    an = {}
    for spec, rec in zip(st.runs, records):
        a = analyse_run(spec, rec, settings)
        a["scenario_step"] = max(float(spec.scenario["run"]["macro_step"]),
                                 float(spec.scenario["hull"]["max_substep"]),
                                 float(spec.scenario["tendon"]["max_substep"]))
        an[spec.key] = a
    cases = sorted({r.scenario.name for r in st.runs})
    modes, eq = _modes_and_equilibria(st, cases)
    claims = evaluate_claims(an, modes, eq, settings, st)

    paths = draw_figures(out, st, an, modes, cases)
    mode_rows = mode_table(cases, an, modes)
    write_statistics(out / "statistics.csv", statistics_rows(an))
    n_ok, n_no, n_na = write_report(out, st, quick, claims, eq, mode_rows, an, modes, cases, paths, t_start)
    results = {"study": st.name, "quick": quick, "settings": settings, "paper": PAPER, "judge": JUDGE,
               "claims": claims, "modes_vs_psd": mode_rows, "equilibrium": eq,
               "modes": {f"{c}-{m}": v.as_dict() for (c, m), v in modes.items()},
               "runs": [{k: v for k, v in a.items() if k not in ("data", "psd")} for a in an.values()],
               "wall_time_s": time.perf_counter() - t_start}
    write_json(out / "results.json", results)
    log(f"reproduce: {n_ok} hold, {n_no} do not, {n_na} n/a of {len(claims)} claims"
        f"{' (a smoke test: windows too short to count)' if quick else ''}; report in {out / 'report.md'} "
        f"({time.perf_counter() - t_start:.0f} s)")
    return out / "report.md"
