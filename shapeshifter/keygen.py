"""``shapeshifter keygen FILE``: a new MAVLink 2 signing key (32 random bytes, 64 hex digits, mode 0600).

Refuses to overwrite an existing file unless ``--force``. Prints how to use the key on each
program; the same file goes to both ends of every link it signs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from companion.airframe.cli import add_config_arguments
from mavlink_dialect.signing_key import write_key_file

USAGE = """\
Use it on both ends of each link (the same file on every machine, copied over a secure channel):
  shapeshifter sitl --key {f}            (or --api-key / --gcs-key: one link kind)
  shapeshifter companion --key {f}       (or --cobot-key / --gcs-key: the Cobot side, the GCS side)
  shapeshifter gcs --key {f}
Each program keeps its signing timestamps beside the key ({f}.<program>.state) or in
--signing-state FILE. Anyone holding the key can command the vehicles: keep it mode 0600."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser)  # every subcommand takes --world/--set/--print-config
    parser.add_argument("file", type=Path, metavar="FILE", help="where to write the key")
    parser.add_argument("--force", action="store_true", help="replace an existing file")


def run(args: argparse.Namespace) -> int:
    path: Path = args.file
    try:
        write_key_file(path, force=args.force)
    except FileExistsError:
        print(f"shapeshifter keygen: {path} exists; keep it, or give --force to replace it", file=sys.stderr)
        return 1
    except OSError as exc:
        print(f"shapeshifter keygen: cannot write {path}: {exc.strerror}", file=sys.stderr)
        return 1
    print(
        f"shapeshifter keygen: wrote a new 32-byte MAVLink 2 signing key to {path} (64 hex digits, mode 0600)"
    )
    print(USAGE.format(f=path))
    return 0
