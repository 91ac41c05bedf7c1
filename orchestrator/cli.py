"""The ``tlp-cosim`` command."""
from __future__ import annotations

import argparse
import sys

from orchestrator import build as _build


def _cmd_build(args) -> int:
    cfg = _build.BuildConfig(tendon_nodes=args.tendon_nodes, hull_strips=args.hull_strips)
    _build.build_all(args.out, cfg)
    return 0


def make_parser() -> argparse.ArgumentParser:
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
    return p


def main(argv=None) -> int:
    parser = make_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        return args.func(args)
    except (ValueError, OSError) as exc:
        print(f"tlp-cosim {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
