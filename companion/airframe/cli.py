"""The airframe on the command line: the options every process takes, and ``shapeshifter config``.

Every console script (``shapeshifter``, ``shapeshifter-companion``, ``-sitl``, ``-gcs``) takes
``--world``, ``--set`` and ``--print-config`` and answers them the same way
(:func:`run_configured`): the effective configuration printed with exit 0, or a bad key named in
one line on stderr with exit 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from .loader import WORLDS, ConfigError, dump_effective

Run = Callable[[argparse.Namespace], int]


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


def run_configured(prog: str, run: Run, args: argparse.Namespace) -> int:
    """Run a parsed command: ``--print-config`` first, a ``ConfigError`` as one line and exit 2."""
    try:
        if getattr(args, "print_config", False):
            print(dump_effective(args.world, args.overrides))
            return 0
        return run(args)
    except ConfigError as exc:
        print(f"{prog}: {exc}", file=sys.stderr)
        return 2


def console_main(
    prog: str,
    description: str,
    add: Callable[[argparse.ArgumentParser], None],
    run: Run,
    argv: Sequence[str] | None = None,
) -> int:
    """A room's own console script (``shapeshifter-companion`` etc.): parse, then :func:`run_configured`."""
    parser = argparse.ArgumentParser(
        prog=prog, description=description, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    add(parser)
    args = parser.parse_args(sys.argv[1:] if argv is None else list(argv))
    return run_configured(prog, run, args)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser)


def run(args: argparse.Namespace) -> int:
    print(dump_effective(args.world, args.overrides))
    return 0
