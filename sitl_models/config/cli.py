"""``shapeshifter config``: print the effective configuration, with derived values."""

from __future__ import annotations

import argparse

from .loader import WORLDS, dump_effective


def add_config_arguments(parser: argparse.ArgumentParser) -> None:
    """The options every subcommand shares: the world and ``--set`` overrides."""
    parser.add_argument("--world", choices=WORLDS, default="titan", help="environment (default titan)")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a parameter, e.g. --set cobot.arm_length_m=0.113 (repeatable)",
    )
    parser.add_argument(
        "--print-config", action="store_true", help="print the effective configuration and exit"
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser)


def run(args: argparse.Namespace) -> int:
    print(dump_effective(args.world, args.overrides))
    return 0
