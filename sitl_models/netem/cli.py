"""``shapeshifter netem``: a fault-injection UDP proxy between a client and a target.

Prints ``netem: listening on HOST:PORT -> HOST:PORT`` when it is ready, then forwards until
SIGINT/SIGTERM or ``--duration``; on exit it prints one JSON object (settings, elapsed seconds,
counters per direction) as its last line. SIGUSR1 cuts ``--cut-dir`` for ``--cut-for`` seconds
from now (a cut on command).
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import time
from collections.abc import Sequence
from types import FrameType

from companion.airframe.cli import add_config_arguments

from .proxy import ProxyLoop, open_sockets, parse_address
from .settings import WHICH, NetemSettings, NetemSettingsError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser)
    parser.add_argument(
        "--listen", required=True, metavar="HOST:PORT", help="where clients send (port 0: any free one)"
    )
    parser.add_argument("--target", required=True, metavar="HOST:PORT", help="where their datagrams go")
    parser.add_argument("--drop", type=float, default=0.0, metavar="PCT", help="loss, %% of datagrams (0)")
    parser.add_argument("--delay-ms", type=float, default=0.0, help="mean delay, ms (0)")
    parser.add_argument("--jitter-ms", type=float, default=0.0, help="delay standard deviation, ms (0)")
    parser.add_argument("--dup", type=float, default=0.0, metavar="PCT", help="duplicates, %% (0)")
    parser.add_argument("--reorder", type=float, default=0.0, metavar="PCT", help="reordered, %% (0)")
    parser.add_argument(
        "--reorder-hold-ms", type=float, default=20.0, help="longest wait of a held datagram (20)"
    )
    parser.add_argument("--cut-at", type=float, default=None, metavar="S", help="cut S seconds after start")
    parser.add_argument(
        "--cut-for", type=float, default=None, metavar="T", help="cut length, s (also for SIGUSR1)"
    )
    parser.add_argument("--cut-dir", choices=WHICH, default="both", help="direction(s) cut (both)")
    parser.add_argument(
        "--impair-dir", choices=WHICH, default="both", help="direction(s) dropped/delayed/... (both)"
    )
    parser.add_argument("--seed", type=int, default=0, help="random seed (0)")
    parser.add_argument("--duration", type=float, default=None, metavar="S", help="stop after S seconds")


# NetemSettings field -> the option that sets it (errors name what the user typed)
_OPTIONS = {
    "drop_pct": "--drop",
    "delay_ms": "--delay-ms",
    "jitter_ms": "--jitter-ms",
    "dup_pct": "--dup",
    "reorder_pct": "--reorder",
    "reorder_hold_ms": "--reorder-hold-ms",
    "cut_at_s": "--cut-at",
    "cut_for_s": "--cut-for",
}


def _in_options(message: str) -> str:
    for field, option in _OPTIONS.items():
        message = message.replace(field, option)
    return message


def settings_from_args(args: argparse.Namespace) -> NetemSettings:
    return NetemSettings(
        drop_pct=args.drop,
        delay_ms=args.delay_ms,
        jitter_ms=args.jitter_ms,
        dup_pct=args.dup,
        reorder_pct=args.reorder,
        reorder_hold_ms=args.reorder_hold_ms,
        cut_at_s=args.cut_at,
        cut_for_s=args.cut_for,
        cut_dir=args.cut_dir,
        impair_dir=args.impair_dir,
        seed=args.seed,
    )


def run(args: argparse.Namespace) -> int:
    try:
        settings = settings_from_args(args)
        listen, target = parse_address(args.listen), parse_address(args.target)
        if args.duration is not None and not args.duration > 0.0:
            raise NetemSettingsError(f"netem: --duration must be > 0 s, got {args.duration}")
    except NetemSettingsError as exc:
        print(f"shapeshifter {_in_options(str(exc))}", file=sys.stderr)
        return 2
    try:
        sockets = open_sockets(listen, target)
    except OSError as exc:
        print(f"shapeshifter netem: cannot open {args.listen} -> {args.target}: {exc}", file=sys.stderr)
        return 1

    def _said(start_s: float, end_s: float, which: str) -> None:
        print(f"netem: cut {which} from {start_s:.3f} s to {end_s:.3f} s", flush=True)

    loop = ProxyLoop(sockets, settings, on_cut=_said)

    def _stop(_sig: int, _frame: FrameType | None) -> None:
        loop.request_stop()

    def _cut(_sig: int, _frame: FrameType | None) -> None:
        if settings.cut_for_s is None:
            print("shapeshifter netem: SIGUSR1 ignored: no --cut-for", file=sys.stderr)
            return
        loop.request_cut(settings.cut_for_s, settings.cut_dir)

    old = {s: signal.signal(s, _stop) for s in (signal.SIGINT, signal.SIGTERM)}
    old[signal.SIGUSR1] = signal.signal(signal.SIGUSR1, _cut)
    t0 = time.monotonic()
    try:
        host, port = sockets.client_side.getsockname()[:2]
        tgt = sockets.target
        print(f"netem: listening on {host}:{port} -> {tgt[0]}:{tgt[1]}", flush=True)
        loop.run(args.duration)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        sockets.close()
    counters = loop.counters()
    t_start = loop.start_s
    report = {
        "listen": f"{host}:{port}",
        "target": f"{tgt[0]}:{tgt[1]}",
        "elapsed_s": round(time.monotonic() - t0, 3),
        "settings": settings.as_dict(),
        "cuts": [[round(a - t_start, 3), round(b - t_start, 3), w] for a, b, w in loop.model.cuts()],
        **{d.value: c.as_dict() for d, c in counters.items()},
    }
    print(json.dumps(report), flush=True)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m sitl_models.netem.cli ...``: the same as ``shapeshifter netem ...``."""
    parser = argparse.ArgumentParser(prog="shapeshifter netem", description=__doc__)
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
