"""The ``shapeshifter`` console script: one entry, a subcommand per process or tool.

Handled here for every subcommand (``companion.airframe.cli.run_configured``, as each room's own
console script does): ``--print-config`` (print the effective configuration and exit 0) and a bad
``--world``/``--set`` (``ConfigError``: one line naming the key on stderr, exit 2). A
subcommand whose module does not exist says "not built yet" (exit 2); one whose module exists but
fails to import says BROKEN with the reason and exits 1 when used, without breaking the others.
Only the selected subcommand's module is imported, so ``shapeshifter --help`` costs no imports.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable, Sequence

# name -> (module that defines `add_arguments(parser)` and `run(args) -> int`, help)
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "sitl": ("sitl_models.cli", "run the Python SITL: PX4-like MAVLink vehicles for the Cobots"),
    "companion": ("companion.cli", "bridge both Cobots and the GCS, run the pair's controllers"),
    "gcs": ("gcs.cli", "operator console: commands, rerun live view, .tlog/.rrd recording"),
    "demo": ("gcs.demo.run", "the full simulated Titan mission (SITL + companion + headless GCS)"),
    "energy": ("sitl_models.energy.cli", "energy analysis: optimum speed, range, terrain heat map"),
    "plan": ("gcs.planner.cli", "roll or fly: plan modes and speeds along a leg by the energy model"),
    "replay": ("gcs.recording.replay_cli", "rebuild a rerun recording from a .tlog"),
    "config": ("companion.airframe.cli", "print the effective configuration (with --set overrides)"),
    "netem": ("sitl_models.netem.cli", "fault-injection UDP proxy: drop, delay, duplicate, reorder, cut"),
    "keygen": ("shapeshifter.keygen", "write a new MAVLink 2 signing key file (for every --key)"),
    "campaign": ("gcs.campaign.cli", "many randomised docking attempts or missions in parallel on Ray"),
}
# The pyproject extra that installs what a subcommand needs beyond the bare (companion) install.
EXTRAS: dict[str, str] = {"sitl": "sitl", "gcs": "gcs", "demo": "all", "energy": "sitl", "replay": "gcs"}


def _selected(argv: Sequence[str]) -> str | None:
    """The subcommand named on the command line (the first word that is one), if any."""
    for word in argv:
        if word in SUBCOMMANDS:
            return word
        if not word.startswith("-"):
            return None
    return None


def build_parser(argv: Sequence[str] = ()) -> argparse.ArgumentParser:
    """The parser; only the selected subcommand's module is imported (``--help`` stays fast:
    the SITL pulls in numba, the GCS rerun, the dialect alone takes ~0.5 s)."""
    parser = argparse.ArgumentParser(
        prog="shapeshifter",
        description="Shapeshifter ground station, companion and SITL (two Cobots on Titan).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    selected = _selected(argv)
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        if name != selected:
            sub.add_parser(name, help=help_text, description=help_text, add_help=False)
            continue
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name and module_name.startswith(exc.name):  # the module (or its package) is absent
                p = sub.add_parser(name, help=help_text, description=help_text)
                p.set_defaults(_missing=f"'shapeshifter {name}' is not built yet ({module_name})", _rc=2)
                continue
            broken: Exception = exc
        except Exception as exc:  # a module that exists but cannot be imported
            broken = exc
        else:
            p = sub.add_parser(name, help=help_text, description=help_text)
            add: Callable[[argparse.ArgumentParser], None] = module.add_arguments
            add(p)
            p.set_defaults(_run=module.run)
            continue
        # One broken module must not take the other subcommands down: say so when it is used.
        reason = f"{module_name} fails to import: {type(broken).__name__}: {broken}"
        if isinstance(broken, ModuleNotFoundError) and name in EXTRAS:
            reason += f" (pip install 'shapeshifter[{EXTRAS[name]}]')"
        p = sub.add_parser(name, help=f"{help_text} [BROKEN]", description=f"{help_text}\n\nBROKEN: {reason}")
        p.set_defaults(_missing=f"'shapeshifter {name}' is broken: {reason}", _rc=1)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    words = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(words)
    args = parser.parse_args(words)
    if args.command is None:
        parser.print_help()
        return 2
    missing = getattr(args, "_missing", None)
    if missing:
        print(missing, file=sys.stderr)
        rc: int = args._rc
        return rc
    from companion.airframe.cli import run_configured

    return run_configured(f"shapeshifter {args.command}", args._run, args)


if __name__ == "__main__":
    sys.exit(main())
