"""The ``tlp-cosim`` command."""
from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path

from orchestrator.app import build as _build

EXIT_FAILED_RUN = 1
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130


def _options_build(sub) -> None:
    """The options of ``tlp-cosim build``, declared beside its handler."""
    b = sub.add_parser("build", help="build every FMU into one folder",
                       description="Build the waves, hull and tendon FMUs with pythonfmu.")
    b.add_argument("--out", default=str(_build.DEFAULT_OUT), help="output folder (default: %(default)s)")
    b.add_argument("--tendon-nodes", type=int, default=_build.BuildConfig.tendon_nodes,
                   help="tendon nodes carrying wave loads, fixed in the FMUs (default: %(default)s)")
    b.add_argument("--hull-strips", type=int, default=_build.BuildConfig.hull_strips,
                   help="hull strips for Morison loads, fixed in the FMUs (default: %(default)s)")
    b.set_defaults(func=_cmd_build)


def _cmd_build(args) -> int:
    cfg = _build.BuildConfig(tendon_nodes=args.tendon_nodes, hull_strips=args.hull_strips)
    _build.build_all(args.out, cfg)
    return 0




def _gamma(text):
    """--gamma: a number, or auto (0: the DNV-RP-C205 / IEC 61400-3 value for Hs and Tp)."""
    if text is None:
        return None
    if str(text).lower() == "auto":
        return 0.0
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"--gamma {text!r}: a number in [1, 20], or auto") from None


def _add_sea_options(p, tp: bool = True) -> None:
    """The sea-state options that run, ensemble and export-ssp share."""
    from fmus.waves.sea_parameters import SEA_STATES
    p.add_argument("--spectrum", choices=SEA_STATES,
                   help="sea state: random (pierson-moskowitz, jonswap), regular (--hs is the wave height, --tp its "
                        "period), or table / series from the scenario's waves.spectrum_table / elevation_series "
                        "(default: the scenario's)")
    if tp:
        p.add_argument("--tp", type=float, help="JONSWAP peak period [s] (0: the PM peak of the same Hs); regular: "
                                                "the wave period [s]")
    p.add_argument("--gamma", help="JONSWAP peak enhancement in [1, 20], or auto: the DNV-RP-C205 / IEC 61400-3 "
                                   "value for Hs and Tp (default: the scenario's, 3.3)")


def _add_export_options(p, duration_help: str, out_help: str) -> None:
    """The options of export-ssp and export-osp: the scenario, the importer's step, the sea, the FMUs."""
    from orchestrator.app.scenario import FORCING, TENDON_MODELS, preset_names
    p.add_argument("scenario", help=f"preset ({', '.join(preset_names())}) or a .toml file")
    p.add_argument("--dt", type=float, default=0.005, help="the importer's fixed step [s] (default: %(default)s)")
    p.add_argument("--tendon", choices=TENDON_MODELS, help="tendon model")
    p.add_argument("--forcing", choices=FORCING, help="which bodies the waves load")
    p.add_argument("--hs", type=float, help="significant wave height [m]")
    _add_sea_options(p)
    p.add_argument("--seed", type=int, help="seed of the random phases")
    p.add_argument("--offset", type=float, help="initial surge of the tendon top [m]")
    p.add_argument("--duration", type=float, help=duration_help)
    p.add_argument("--nodes", type=int, help="tendon nodes")
    p.add_argument("--pairing", choices=("hull-motion", "tendon-motion"),
                   help="which body takes the motion in the explicit exchange (default: the pairing of smaller "
                        "loop gain, printed with both gains; docs/coupling.md)")
    p.add_argument("--fmu-dir", help="use the FMUs in this folder instead of building them")
    p.add_argument("--out", help=out_help)


def _sea_overrides(args, tp: bool = True) -> dict:
    return {"spectrum": args.spectrum, "gamma": _gamma(args.gamma), **({"Tp": args.tp} if tp else {})}


def _options_run(sub) -> None:
    """The options of ``tlp-cosim run``, declared beside its handler."""
    from orchestrator.engine.coupling import SCHEMES
    from orchestrator.app.scenario import FORCING, TENDON_MODELS, preset_names

    r = sub.add_parser("run", help="run a scenario (a preset or a TOML file)",
                       description="Run a scenario and write its result folder: timeseries.csv, run.json, "
                                   "results.nc (netCDF of it all), summary.png, and with the options elevation.csv, "
                                   "tendon_shape.csv and tendon_loads.png (docs/results.md). Options left out take "
                                   "the scenario's values. A list that starts with a minus may be given as it is "
                                   "(--elevation-at -100,0,100).")
    r.add_argument("scenario", help=f"preset ({', '.join(preset_names())}) or path to a .toml file")
    r.add_argument("--tendon", choices=TENDON_MODELS, help="tendon model (default: the scenario's, beam)")
    r.add_argument("--forcing", choices=FORCING,
                   help="none: free vibration from --offset; hull: waves on the hull only; all: hull and tendon")
    r.add_argument("--hs", type=float, help="significant wave height [m]")
    _add_sea_options(r)
    r.add_argument("--seed", type=int, help="seed of the random phases")
    r.add_argument("--duration", type=float, help="simulated time [s]")
    r.add_argument("--dt", type=float, help="macro (communication) step [s]")
    r.add_argument("--output-interval", type=float, help="time between written rows [s]")
    r.add_argument("--shape-interval", type=float,
                   help="time between snapshots of every tendon node (tendon_shape.csv, results.nc) [s]; 0: none")
    r.add_argument("--nodes", type=int, help="tendon nodes (FMUs are built for it on first use)")
    r.add_argument("--strips", type=int, help="hull strips (FMUs are built for it on first use)")
    r.add_argument("--coupling", choices=SCHEMES,
                   help="coupling scheme (auto: newton-motion-force for the beam, ijcsa for the spring)")
    r.add_argument("--iterations", type=int, help="corrector iterations of the coupling scheme")
    r.add_argument("--offset", type=float, help="initial surge of the tendon top [m]")
    r.add_argument("--wave-evaluation", choices=("local", "fmu"),
                   help="local (default): the hull and tendon FMUs evaluate the sea at their own stations; "
                        "fmu: the waves FMU does, connected through FMI (the same sea, bit for bit)")
    r.add_argument("--solver", choices=("cosim", "monolithic"), default="cosim",
                   help="co-simulation of the FMUs (default) or the monolithic reference")
    r.add_argument("--fmu-dir", help="use the FMUs in this folder instead of building them")
    r.add_argument("--out", help="result folder (default: results/<scenario>_<tendon>_<forcing>_hs<Hs>_seed<seed>)")
    r.add_argument("--quiet", action="store_true", help="no progress line")
    r.add_argument("--overwrite", action="store_true",
                   help="replace the results of another run in --out (refused otherwise)")
    r.add_argument("--no-figure", action="store_true", help="do not draw summary.png")
    r.add_argument("--elevation-at", help="positions y [m] along the waves, e.g. -50,0,100: their wave elevation "
                                          "into elevation.csv and results.nc")
    r.set_defaults(func=_cmd_run)


def _cmd_run(args) -> int:
    from orchestrator.app import api
    from orchestrator.app.runner import default_out_dir
    from orchestrator.app.scenario import load_scenario, step_warnings

    sc = load_scenario(args.scenario).with_overrides({
        "tendon": {"model": args.tendon},
        "waves": {"Hs": args.hs, "seed": args.seed, **_sea_overrides(args)},
        "run": {"forcing": args.forcing, "duration": args.duration, "macro_step": args.dt,
                "output_interval": args.output_interval, "shape_interval": args.shape_interval,
                "coupling": args.coupling,
                "coupling_iterations": args.iterations, "initial_offset": args.offset,
                "wave_evaluation": args.wave_evaluation},
        "build": {"tendon_nodes": args.nodes, "hull_strips": args.strips},
    })
    for w in step_warnings(sc):
        print(f"tlp-cosim run: warning: {w}", file=sys.stderr)
    out = args.out or default_out_dir(sc, args.solver)
    points = None if args.elevation_at is None else [float(y) for y in args.elevation_at.split(",") if y.strip()]
    res = api.run(sc, out, overwrite=args.overwrite, solver=args.solver, fmu_dir=args.fmu_dir,
                  progress=not args.quiet, figure=not args.no_figure, elevation_at=points,
                  log=(lambda *a: None) if args.quiet else (lambda m: print(m, file=sys.stderr)))
    if args.quiet:
        for w in res.warnings:          # warnings are shown even when quiet
            print(f"tlp-cosim run: warning: {w}", file=sys.stderr)
    if res.status != "completed":
        kept = f"results up to t = {res.end_time_s:g} s kept in {out}" if res.end_time_s > 0 else \
            f"no step completed; run.json in {out}"
        print(f"tlp-cosim run: {' '.join(res.message.split())}; {kept}", file=sys.stderr)
        return EXIT_INTERRUPTED if res.status == "interrupted" else EXIT_FAILED_RUN
    wall = float(res.run_json["wall_time_s"])
    print(f"{sc.name}: {res.end_time_s:g} s simulated in {wall:.1f} s wall "
          f"({res.end_time_s / max(wall, 1e-9):.1f} sim-s/s); results in {out}")
    return 0


def _options_plot(sub) -> None:
    """The options of ``tlp-cosim plot``, declared beside its handler."""
    pl = sub.add_parser("plot", help="draw a result folder's summary figure again",
                        description="Draw summary.png (surge, pitch, top tension and wave elevation with their "
                                    "PSDs) from a result folder written by tlp-cosim run.")
    pl.add_argument("folder", help="a result folder (with run.json and timeseries.csv)")
    pl.add_argument("--out", help="the figure's file (default: FOLDER/summary.png; .png, .pdf or .svg)")
    pl.set_defaults(func=_cmd_plot)


def _cmd_plot(args) -> int:
    from orchestrator.app.api import open_results
    res = open_results(args.folder)
    path = res.plot(args.out)
    print(f"{path}: {res.scenario.name}, {res.status} at t = {res.end_time_s:g} s")
    return 0


def _options_modes(sub) -> None:
    """The options of ``tlp-cosim modes``, declared beside its handler."""
    from orchestrator.app.scenario import TENDON_MODELS, preset_names

    m = sub.add_parser("modes", help="natural frequencies and mode shapes about the static equilibrium",
                       description="Linearise the coupled hull and tendon about their static equilibrium in "
                                   "still water and print the natural frequencies (undamped).")
    m.add_argument("scenario", help=f"preset ({', '.join(preset_names())}) or path to a .toml file")
    m.add_argument("--tendon", choices=TENDON_MODELS, help="tendon model (default: the scenario's, beam)")
    m.add_argument("--nodes", type=int, help="tendon nodes")
    m.add_argument("-n", type=int, default=8, help="modes to print (default: %(default)s)")
    m.add_argument("--all", action="store_true", help="print every mode")
    m.add_argument("--json", help="also write frequencies and mode shapes to this JSON file")
    m.set_defaults(func=_cmd_modes)


def _cmd_modes(args) -> int:
    from orchestrator.reference.modes import natural_modes
    from orchestrator.app.scenario import load_scenario

    sc = load_scenario(args.scenario).with_overrides({"tendon": {"model": args.tendon},
                                                      "build": {"tendon_nodes": args.nodes}})
    res = natural_modes(sc, n_modes=max(args.n, 1) if not args.all else 10**6)
    print(f"{sc.name}, {res.tendon_model} tendon: static equilibrium pitch {res.equilibrium_pitch_rad:.4f} rad, "
          f"top tension {res.equilibrium_tension_N:.4g} N"
          + (f", hinge offset {res.equilibrium_offset_m:.4g} m (current)" if res.equilibrium_offset_m else ""))
    shown = res.modes if args.all else res.modes[:args.n]
    heave = any(m.heave_energy > 0 for m in res.modes)
    print(f"{'mode':>4} {'f [Hz]':>10} {'period [s]':>10}  {'kind':15} {'energy: tendon':>14} {'hull surge':>10} "
          f"{'hull pitch':>10}" + (f" {'hull heave':>10}" if heave else ""))
    for i, m in enumerate(shown, start=1):
        print(f"{i:4d} {m.frequency_hz:10.5f} {1 / m.frequency_hz:10.3f}  {m.label:15} {m.tendon_energy:14.3f} "
              f"{m.hull_surge_energy:10.3f} {m.pitch_energy:10.3f}" + (f" {m.heave_energy:10.3f}" if heave else ""))
    print(f"pendulum surge: {res.dominant('surge').frequency_hz:.5f} Hz; "
          f"hull pitch: {res.dominant('pitch').frequency_hz:.5g} Hz")
    if args.json:
        d = res.as_dict()
        d["modes"] = [{**m.as_dict(), "shape": m.shape.tolist()} for m in res.modes]
        d["heights_m"] = [float(h) for h in res.heights]
        from orchestrator.app.atomic import write_json
        write_json(Path(args.json), d)
        print(f"modes written to {args.json}")
    return 0


def _options_reproduce(sub) -> None:
    """The options of ``tlp-cosim reproduce``, declared beside its handler."""
    rp = sub.add_parser("reproduce", help="run every scenario of the paper and write a report",
                        description="Run the paper's study (orchestrator/campaigns/studies/paper.toml), analyse it and "
                                    "write report.md / report.html with figures and the claims table.")
    rp.add_argument("--quick", action="store_true", help="short runs (about 2 minutes), for CI")
    rp.add_argument("--jobs", type=int, help="runs in parallel (default: the study's, 2)")
    rp.add_argument("--study", default="paper", help="a study name or TOML file (default: %(default)s)")
    rp.add_argument("--out", help="report folder (default: results/reproduce[-quick])")
    rp.add_argument("--fmu-dir", help="use the FMUs in this folder instead of building them")
    rp.set_defaults(func=_cmd_reproduce)


def _cmd_reproduce(args) -> int:
    from pathlib import Path

    from orchestrator.campaigns.reproduction import reproduce

    out = Path(args.out or ("results/reproduce-quick" if args.quick else "results/reproduce"))
    reproduce(out, quick=args.quick, jobs=args.jobs, study=args.study,
              log=lambda m: print(m, file=sys.stderr), fmu_dir=args.fmu_dir)
    print(f"report: {out / 'report.md'} and {out / 'report.html'}")
    return 0


def _options_ensemble(sub) -> None:
    """The options of ``tlp-cosim ensemble``, declared beside its handler."""
    from orchestrator.app.scenario import FORCING, TENDON_MODELS, preset_names

    e = sub.add_parser("ensemble", help="many sea realisations and sea states in parallel, on Dask",
                       description="Run one co-simulation per (seed, Hs, Tp) on a Dask cluster (a local cluster "
                                   "of worker processes unless --scheduler is given); write one result folder per "
                                   "realisation, summary.csv and ensemble_statistics.csv. A rerun skips the "
                                   "realisations already done.")
    e.add_argument("scenario", help=f"base scenario: preset ({', '.join(preset_names())}) or a .toml file")
    e.add_argument("--seeds", required=True, help="seeds, e.g. 1-20 or 1,4,9")
    e.add_argument("--hs", help="significant wave heights [m], e.g. 6,9 (default: the scenario's)")
    e.add_argument("--tp", help="peak periods [s] for JONSWAP, e.g. 12,14 (default: the scenario's)")
    _add_sea_options(e, tp=False)
    e.add_argument("--tendon", choices=TENDON_MODELS, help="tendon model")
    e.add_argument("--forcing", choices=FORCING, help="which bodies the waves load")
    e.add_argument("--duration", type=float, help="simulated time per realisation [s]")
    e.add_argument("--dt", type=float, help="macro step [s]")
    e.add_argument("--nodes", type=int, help="tendon nodes")
    e.add_argument("--transient", default="auto",
                   help="seconds cut before statistics, or auto: the start-up's end found in the runs "
                        "(MSER on surge, pitch and tension; docs/ensembles.md) (default: %(default)s)")
    e.add_argument("--block", default="auto",
                   help="block length for the block maxima [s], or auto: 2.5 periods of the slowest mode, at "
                        "least 60 s (default: %(default)s)")
    e.add_argument("--mpm-durations", default="10800",
                   help="durations [s] of the most probable extremes, besides one run's (default: %(default)s)")
    e.add_argument("--workers", type=int, default=2, help="local worker processes (default: %(default)s)")
    e.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. tcp://10.0.0.5:8786")
    e.add_argument("--fmu-dir", help="FMUs to use (a path every worker sees; default: build them here)")
    e.add_argument("--out", help="ensemble folder (default: results/ensemble_<scenario>_<tendon>_<forcing>)")
    e.add_argument("--keep-failed", action="store_true",
                   help="on a rerun, keep the realisations that failed instead of running them again")
    e.add_argument("--figures", action="store_true",
                   help="draw each realisation's summary.png too (off: about 1 s per realisation; every "
                        "realisation's folder holds results.nc either way)")
    e.set_defaults(func=_cmd_ensemble)


def _cmd_ensemble(args) -> int:
    from pathlib import Path

    from orchestrator.campaigns.ensemble import expand, parse_list, run_ensemble
    from orchestrator.app.scenario import load_scenario

    base = load_scenario(args.scenario).with_overrides({
        "tendon": {"model": args.tendon}, "waves": _sea_overrides(args, tp=False),
        "run": {"duration": args.duration, "forcing": args.forcing, "macro_step": args.dt},
        "build": {"tendon_nodes": args.nodes}})
    seeds = parse_list(args.seeds, int, "--seeds")
    hs = parse_list(args.hs, float, "--hs") if args.hs else None
    tp = parse_list(args.tp, float, "--tp") if args.tp else None
    if not 1 <= args.workers <= 256:
        raise ValueError(f"--workers {args.workers}: allowed 1 to 256")
    transient = args.transient
    if transient != "auto":
        try:
            transient = float(transient)
        except ValueError:
            raise ValueError(f"--transient {args.transient!r}: 'auto' or a number of seconds") from None
        if not (0.0 <= transient < base["run"]["duration"]):
            raise ValueError(f"--transient {args.transient}: must be in [0, duration = {base['run']['duration']:g}) s")
    block = args.block
    if block != "auto":
        try:
            block = float(block)
        except ValueError:
            raise ValueError(f"--block {args.block!r}: 'auto' or a number of seconds") from None
        if not (1.0 <= block <= base["run"]["duration"]):
            raise ValueError(f"--block {args.block}: must be in [1, duration = {base['run']['duration']:g}] s")
    durations = parse_list(args.mpm_durations, float, "--mpm-durations")
    if any(not (0 < D <= 1e7) for D in durations):
        raise ValueError(f"--mpm-durations {args.mpm_durations}: each must be in (0, 1e7] s")
    reals = expand(base, seeds, hs, tp)
    out = Path(args.out or f"results/ensemble_{base.name}_{base['tendon']['model']}_{base['run']['forcing']}")
    import signal
    # a Ctrl-C is a KeyboardInterrupt here even where the shell started us with SIGINT ignored (a
    # background job of a script), as `run` takes it through its own handler
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        info = run_ensemble(reals, out, workers=args.workers, scheduler=args.scheduler, transient=transient,
                            fmu_dir=args.fmu_dir, log=lambda m: print(m, file=sys.stderr),
                            retry_failed=not args.keep_failed, block=block, mpm_durations=tuple(durations),
                            figures=args.figures)
    except KeyboardInterrupt:
        done = sum(1 for r in reals if (out / "runs" / r.folder / "summary.json").is_file())
        print(f"tlp-cosim ensemble: interrupted: {done} of {len(reals)} realisations finished and are kept in "
              f"{out / 'runs'}; the same command runs the other {len(reals) - done} and writes the summary",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    print(f"ensemble: {info['completed']} completed, {info['failed']} failed, {info['lost']} lost, "
          f"{info['skipped']} already done; {info['wall_time_s']:.0f} s wall; summary in {info['summary']}")
    return 0 if info["lost"] == 0 else EXIT_FAILED_RUN


def _export_setup(args):
    """The scenario and the FMU folder of export-ssp and export-osp (the same options for both)."""
    from orchestrator.app import build as _build
    from orchestrator.app.runner import ensure_fmus
    from orchestrator.app.scenario import load_scenario

    sc = load_scenario(args.scenario).with_overrides({
        "tendon": {"model": args.tendon}, "waves": {"Hs": args.hs, "seed": args.seed, **_sea_overrides(args)},
        "run": {"forcing": args.forcing, "duration": args.duration, "initial_offset": args.offset},
        "build": {"tendon_nodes": args.nodes}})
    if not 0 < args.dt <= 1.0:
        raise ValueError(f"--dt {args.dt}: the step must be in (0, 1] s")
    fmu_dir = args.fmu_dir or ensure_fmus(_build.BuildConfig(sc["build"]["tendon_nodes"], sc["build"]["hull_strips"]),
                                          log=lambda m: print(m, file=sys.stderr))
    return sc, fmu_dir


def _options_export_ssp(sub) -> None:
    """The options of ``tlp-cosim export-ssp``, declared beside its handler."""
    x = sub.add_parser("export-ssp", help="write the coupled system as an SSP file for other FMI tools",
                       description="Write SystemStructure.ssd, the FMUs and the parameter set of a scenario into "
                                   "an .ssp file (SSP 1.0) for a generic fixed-step master (libcosim, fmpy).")
    _add_export_options(x, "stop time written as the default experiment [s]",
                        "the .ssp file to write (default: <scenario>.ssp)")
    x.set_defaults(func=_cmd_export_ssp)


def _cmd_export_ssp(args) -> int:
    from pathlib import Path

    from orchestrator.app.exports import export_ssp
    sc, fmu_dir = _export_setup(args)
    out = Path(args.out or f"{sc.name}.ssp")
    notes = []
    export_ssp(sc, out, fmu_dir, step=args.dt, log=notes.append, pairing=args.pairing)
    print(f"{out}: SSP 1.0 of {sc.name} for a fixed step of {args.dt:g} s (explicit Jacobi exchange, {notes[0]}); "
          f"run it with libcosim or fmpy (docs/other-tools.md)")
    return 0


def _options_export_osp(sub) -> None:
    """The options of ``tlp-cosim export-osp``, declared beside its handler."""
    xo = sub.add_parser("export-osp", help="write the coupled system as an OSP system structure for libcosim",
                        description="Write OspSystemStructure.xml and the FMUs of a scenario into a folder, the "
                                    "Open Simulation Platform's own configuration format (libcosim, cosim CLI).")
    _add_export_options(xo, "end time written into the structure [s]", "the folder to write (default: <scenario>-osp)")
    xo.set_defaults(func=_cmd_export_osp)


def _cmd_export_osp(args) -> int:
    from pathlib import Path

    from orchestrator.app.exports import export_osp
    sc, fmu_dir = _export_setup(args)
    notes = []
    path = export_osp(sc, Path(args.out or f"{sc.name}-osp"), fmu_dir, step=args.dt, log=notes.append,
                      pairing=args.pairing)
    print(f"{path}: OSP system structure of {sc.name} for a fixed step of {args.dt:g} s ({notes[0]}), beside its "
          f"FMUs; run it "
          f"with libcosim (CosimExecution.from_osp_config_file, or cosim run {path.parent}) (docs/other-tools.md)")
    return 0


def _options_show(sub) -> None:
    """The options of ``tlp-cosim show``, declared beside its handler."""
    from orchestrator.app.scenario import preset_names

    sh = sub.add_parser("show", help="print a scenario resolved, every key with its value, as TOML",
                        description="Print the scenario as the run would see it: the preset or file with every "
                                    "default filled in and every value checked. With --annotated, each key carries "
                                    "its unit, meaning and range as a comment (a template for your own files).")
    sh.add_argument("scenario", help=f"preset ({', '.join(preset_names())}) or a .toml file")
    sh.add_argument("--annotated", action="store_true", help="a comment with unit, meaning and range on every key")
    sh.add_argument("--out", help="write to this file instead of the standard output")
    sh.set_defaults(func=_cmd_show)


def _cmd_show(args) -> int:
    from orchestrator.app import toml_io
    from orchestrator.app.scenario import load_scenario
    from orchestrator.app.schema import SECTIONS
    sc = load_scenario(args.scenario)
    if args.annotated:
        notes = {s: {p.name: "; ".join(x for x in (f"[{p.unit}]" if p.unit else "", p.description,
                                                    f"allowed {p.describe()}" if p.describe() else "") if x)
                     for p in ps} for s, ps in SECTIONS.items()}
        text = (f"# {sc.name}: every key of a scenario, resolved from {sc.origin} (tlp-cosim show --annotated)\n\n"
                + toml_io.annotated(sc.data, notes))
    else:
        text = toml_io.dumps(sc.data)
    if args.out:
        Path(args.out).write_text(text)
    else:
        sys.stdout.write(text)
    return 0


def _options_schema(sub) -> None:
    """The options of ``tlp-cosim schema``, declared beside its handler."""
    sc = sub.add_parser("schema", help="the JSON Schema of a scenario file, for editors that check TOML",
                        description="Print (or write) the JSON Schema of a scenario file: every section and key "
                                    "with its type, range and default (orchestrator/app/schema.py).")
    sc.add_argument("--out", help="write it to this file instead of printing it")
    sc.set_defaults(func=_cmd_schema)


def _cmd_schema(args) -> int:
    import json

    from orchestrator.app.schema import json_schema
    text = json.dumps(json_schema(), indent=1)
    if args.out:
        Path(args.out).write_text(text + "\n")
        print(f"JSON Schema of a scenario file written to {args.out}")
    else:
        print(text)
    return 0


def _version_text() -> str:
    from importlib import metadata
    try:
        v = metadata.version("tlp-cosim")
    except metadata.PackageNotFoundError:
        v = "(not installed)"
    return f"tlp-cosim {v}, FMU sources {_build.source_hash()[:12]}, Python {sys.version.split()[0]}"


def make_parser() -> argparse.ArgumentParser:
    """The command line: each sub-command's options are declared by its ``_options_*`` beside its handler."""
    p = argparse.ArgumentParser(
        prog="tlp-cosim",
        description="Co-simulation of a tension leg platform in random seas (FMI 2.0 components).")
    p.add_argument("--version", action="version", version=_version_text())
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    for options in (_options_build, _options_run, _options_modes, _options_reproduce, _options_ensemble,
                    _options_export_ssp, _options_schema, _options_plot, _options_export_osp, _options_show):
        options(sub)
    return p


def _check_paths(args) -> None:
    """Folders and files named on the command line, before anything is computed."""
    fmu_dir = getattr(args, "fmu_dir", None)
    if fmu_dir is not None and not Path(fmu_dir).is_dir():
        raise FileNotFoundError(f"--fmu-dir {fmu_dir}: no such folder")
    json_out = getattr(args, "json", None)
    if json_out is not None and (Path(json_out).is_dir() or not Path(json_out).resolve().parent.is_dir()):
        raise ValueError(f"--json {json_out}: not a file in an existing folder")


def _one_line(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.strerror:
        return f"{exc.filename}: {exc.strerror}" if exc.filename else exc.strerror
    text = str(exc.args[0]) if isinstance(exc, KeyError) and exc.args else str(exc)
    return " ".join(text.split()) or type(exc).__name__


_NUMBER_LIST = re.compile(r"^-\d*\.?\d+(?:[eE][-+]?\d+)?(?:,-?\d*\.?\d+(?:[eE][-+]?\d+)?)+$")


def _glue_number_lists(argv: list[str]) -> list[str]:
    """``--elevation-at -100,0,100`` as ``--elevation-at=-100,0,100``: argparse takes a value that starts
    with a minus and is not a plain number for an option, and stops with "expected one argument"."""
    out = []
    for a in argv:
        if out and out[-1].startswith("--") and "=" not in out[-1] and _NUMBER_LIST.match(a):
            out[-1] = f"{out[-1]}={a}"
        else:
            out.append(a)
    return out


def main(argv=None) -> int:
    """Run one command; every expected error is one line on stderr and exit 2 (bad input, a fault of
    the setup), a run that stops inside the model exit 1, an interrupted one exit 130. Anything else
    is a bug: one line too, exit 1, with the traceback only if TLP_COSIM_DEBUG is set."""
    import zipfile

    parser = make_parser()
    args = parser.parse_args(_glue_number_lists(sys.argv[1:] if argv is None else list(argv)))
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    from orchestrator.app.scenario import ScenarioError
    from orchestrator.campaigns.ensemble import SetupError
    from orchestrator.engine.cosimulation import CouplingError, InterfaceError
    from orchestrator.app.runner import FmuLoadError
    from orchestrator.engine.slave import FmuError
    expected = (ScenarioError, InterfaceError, FmuError, FmuLoadError, SetupError, CouplingError, OSError, ValueError,
                KeyError, zipfile.BadZipFile)
    try:
        _check_paths(args)
        return args.func(args)
    except KeyboardInterrupt:
        print(f"tlp-cosim {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except expected as exc:
        print(f"tlp-cosim {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # noqa: BLE001 - a bug: still one line, unless asked for the traceback
        if os.environ.get("TLP_COSIM_DEBUG"):
            raise
        print(f"tlp-cosim {args.command}: internal error: {type(exc).__name__}: {_one_line(exc)} "
              "(a bug: please report it; TLP_COSIM_DEBUG=1 shows the traceback)", file=sys.stderr)
        return EXIT_FAILED_RUN


def entry():
    """The ``tlp-cosim`` command: ``main``, then an exit that skips the teardown of native libraries.

    Every result file is closed by the time ``main`` returns. What is left is the interpreter's
    finalisation, which also runs the static destructors of the FMUs' native libraries (pythonfmu's
    C++ wrapper around this very interpreter) and of LLVM (numba): on this machine that teardown
    has aborted the process after a complete run ("corrupted double-linked list", exit 134),
    intermittently. A command line tool has nothing to gain from it (docs/fmi-notes.md).
    """
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    entry()
