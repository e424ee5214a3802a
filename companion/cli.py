"""The ``shapeshifter`` console script: one entry, a subcommand per process or tool.

Handled here for every subcommand: ``--print-config`` (print the effective configuration and exit 0)
and a bad ``--world``/``--set`` (``ConfigError``: one line naming the key on stderr, exit 2).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable, Sequence

# name -> (module that defines `add_arguments(parser)` and `run(args) -> int`, help)
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "sitl": ("sitl_models.cli", "run the Python SITL: PX4-like MAVLink vehicles for the Cobots"),
    "companion": ("companion.app_cli", "bridge both Cobots and the GCS, run the pair's controllers"),
    "gcs": ("gcs.cli", "operator console: commands, rerun live view, .tlog/.rrd recording"),
    "demo": ("gcs.demo", "the full simulated Titan mission (SITL + companion + headless GCS)"),
    "energy": ("sitl_models.energy.cli", "energy analysis: optimum speed, range, terrain heat map"),
    "replay": ("gcs.replay_cli", "rebuild a rerun recording from a .tlog"),
    "config": ("sitl_models.config.cli", "print the effective configuration (with --set overrides)"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="shapeshifter",
        description="Shapeshifter ground station, companion and SITL (two Cobots on Titan).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if not exc.name or not module_name.startswith(exc.name):
                raise
            p.set_defaults(_missing=f"'shapeshifter {name}' is not built yet ({module_name})")
            continue
        add: Callable[[argparse.ArgumentParser], None] = module.add_arguments
        add(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    missing = getattr(args, "_missing", None)
    if missing:
        print(missing, file=sys.stderr)
        return 2
    from sitl_models.config import ConfigError, dump_effective

    run: Callable[[argparse.Namespace], int] = args._run
    try:
        if getattr(args, "print_config", False):
            print(dump_effective(args.world, args.overrides))
            return 0
        return run(args)
    except ConfigError as exc:
        print(f"shapeshifter {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
