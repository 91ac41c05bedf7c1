"""The ``tlp-cosim`` command."""
from __future__ import annotations

import argparse
import sys

from orchestrator import build as _build

EXIT_FAILED_RUN = 1
EXIT_BAD_INPUT = 2


def _cmd_build(args) -> int:
    cfg = _build.BuildConfig(tendon_nodes=args.tendon_nodes, hull_strips=args.hull_strips)
    _build.build_all(args.out, cfg)
    return 0


def _cmd_run(args) -> int:
    from orchestrator.runner import default_out_dir, run_scenario
    from orchestrator.scenario import load_scenario

    sc = load_scenario(args.scenario).with_overrides({
        "tendon": {"model": args.tendon},
        "waves": {"Hs": args.hs, "seed": args.seed},
        "run": {"forcing": args.forcing, "duration": args.duration, "macro_step": args.dt,
                "output_interval": args.output_interval, "coupling": args.coupling,
                "coupling_iterations": args.iterations, "initial_offset": args.offset},
        "build": {"tendon_nodes": args.nodes, "hull_strips": args.strips},
    })
    out = args.out or default_out_dir(sc, args.solver)
    res = run_scenario(sc, out, solver=args.solver, fmu_dir=args.fmu_dir, progress=not args.quiet,
                       log=(lambda *a: None) if args.quiet else (lambda m: print(m, file=sys.stderr)))
    if res.status != "completed":
        print(f"tlp-cosim run: {res.message}", file=sys.stderr)
        print(f"tlp-cosim run: results up to t = {res.end_time:g} s kept in {out}", file=sys.stderr)
        return EXIT_FAILED_RUN
    print(f"{sc.name}: {res.end_time:g} s simulated in {res.wall_time:.1f} s wall "
          f"({res.end_time / max(res.wall_time, 1e-9):.1f} sim-s/s); results in {out}")
    return 0


def make_parser() -> argparse.ArgumentParser:
    from orchestrator.coupling import ALGORITHMS
    from orchestrator.scenario import FORCING, TENDON_MODELS, preset_names

    p = argparse.ArgumentParser(
        prog="tlp-cosim",
        description="Co-simulation of a tension leg platform in random seas (FMI 2.0 components).")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    b = sub.add_parser("build", help="build every FMU into one folder",
                       description="Build the waves, hull and tendon FMUs with pythonfmu.")
    b.add_argument("--out", default=str(_build.DEFAULT_OUT), help="output folder (default: %(default)s)")
    b.add_argument("--tendon-nodes", type=int, default=_build.BuildConfig.tendon_nodes,
                   help="tendon nodes carrying wave loads, fixed in the FMUs (default: %(default)s)")
    b.add_argument("--hull-strips", type=int, default=_build.BuildConfig.hull_strips,
                   help="hull strips for Morison loads, fixed in the FMUs (default: %(default)s)")
    b.set_defaults(func=_cmd_build)

    r = sub.add_parser("run", help="run a scenario (a preset or a TOML file)",
                       description="Run a scenario and write timeseries.csv and run.json to a result folder. "
                                   "Options left out take the scenario's values.")
    r.add_argument("scenario", help=f"preset ({', '.join(preset_names())}) or path to a .toml file")
    r.add_argument("--tendon", choices=TENDON_MODELS, help="tendon model (default: the scenario's, beam)")
    r.add_argument("--forcing", choices=FORCING,
                   help="none: free vibration from --offset; hull: waves on the hull only; all: hull and tendon")
    r.add_argument("--hs", type=float, help="significant wave height [m]")
    r.add_argument("--seed", type=int, help="seed of the random phases")
    r.add_argument("--duration", type=float, help="simulated time [s]")
    r.add_argument("--dt", type=float, help="macro (communication) step [s]")
    r.add_argument("--output-interval", type=float, help="time between written rows [s]")
    r.add_argument("--nodes", type=int, help="tendon nodes (FMUs are built for it on first use)")
    r.add_argument("--strips", type=int, help="hull strips (FMUs are built for it on first use)")
    r.add_argument("--coupling", choices=sorted(ALGORITHMS), help="coupling scheme")
    r.add_argument("--iterations", type=int, help="corrector iterations of the coupling scheme")
    r.add_argument("--offset", type=float, help="initial surge of the tendon top [m]")
    r.add_argument("--solver", choices=("cosim", "monolithic"), default="cosim",
                   help="co-simulation of the FMUs (default) or the monolithic reference")
    r.add_argument("--fmu-dir", help="use the FMUs in this folder instead of building them")
    r.add_argument("--out", help="result folder (default: results/<scenario>_<tendon>_<forcing>_hs<Hs>_seed<seed>)")
    r.add_argument("--quiet", action="store_true", help="no progress line")
    r.set_defaults(func=_cmd_run)
    return p


def main(argv=None) -> int:
    parser = make_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    from orchestrator.master import InterfaceError
    from orchestrator.scenario import ScenarioError
    from orchestrator.slave import FmuError
    try:
        return args.func(args)
    except (ScenarioError, InterfaceError, FileNotFoundError, ValueError, KeyError) as exc:
        text = str(exc.args[0]) if isinstance(exc, KeyError) and exc.args else str(exc)
        msg = text.splitlines()[0] if text else type(exc).__name__
        print(f"tlp-cosim {args.command}: error: {msg}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except FmuError as exc:
        print(f"tlp-cosim {args.command}: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"tlp-cosim {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
