"""``shapeshifter sitl``: the physics plus one PX4-like MAVLink vehicle per Cobot.

Ports as PX4 SITL (instance N = Cobot N, sysid N+1, compid 1):

* API/offboard link: binds ``--api-bind-base``+N (14580+N), sends to ``--api-remote-base``+N
  (14540+N) until a client talks, then to whoever sent last (MAVSDK: ``udpin://0.0.0.0:14540``).
* GCS link: binds ``--gcs-bind-base``+N (18570+N), sends to ``--gcs-remote-port`` (14550);
  ``--no-gcs-link`` disables it.

MAVLink 2 signing: ``--key FILE`` signs both links of every Cobot (``--api-key`` / ``--gcs-key``:
one link kind, another key); link id 0 on the GCS link and 1 on the API link (PX4 SITL's mavlink
instances). Unsigned frames are rejected and counted, except on a link kind named by
``--accept-unsigned api|gcs`` (MAVSDK cannot sign). Timestamps and accepted streams persist in
``--signing-state FILE`` (default: beside the key, ``KEY.sitl.state``).

Explicit per-Cobot lists (``--api-bind-ports 0,0``: 0 lets the OS choose) override the bases. When
the sockets are bound a JSON line ``{"event": "ready", ...}`` with every port goes to stdout; on exit
a JSON line ``{"event": "stopped", ...}`` with the counters. SIGINT or SIGTERM stops it cleanly; so
does the end of its launcher's parent pipe (``--parent-fd``, :mod:`shapeshifter.parent_watch`).
"""

from __future__ import annotations

import argparse
import json
import logging
import signal
import socket
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import Any

from companion.airframe.cli import add_config_arguments, console_main
from companion.airframe.loader import ConfigError, dump_effective, load_airframe
from mavlink_dialect.signing import LinkSigning, SigningState, default_state_path
from mavlink_dialect.signing_key import load_key
from shapeshifter.parent_watch import watch_parent
from sitl_models.vehicle.mavlink.link import UdpMavLink

from .sim_loop import LoopOptions, SimLoop
from .terrain import TERRAIN_NAMES, terrain_by_name
from .vehicle.vehicle import Vehicle
from .world import World

log = logging.getLogger("shapeshifter.sitl")


def _ports(text: str) -> list[int]:
    try:
        ports = [int(x) for x in text.split(",") if x.strip()]
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected comma-separated port numbers, got {text!r}") from exc
    if any(not 0 <= p <= 65535 for p in ports):
        raise argparse.ArgumentTypeError(f"ports must be in 0..65535, got {text!r}")
    return ports


def _param(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    try:
        if not sep or not name.strip():
            raise ValueError
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, e.g. COM_OF_LOSS_T=5, got {text!r}") from None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser)
    parser.add_argument("--cobots", type=int, default=2, help="number of Cobots (default 2)")
    parser.add_argument(
        "--terrain",
        choices=TERRAIN_NAMES,
        default="flat",
        help="terrain (default flat)",
    )
    parser.add_argument("--slope-deg", type=float, default=5.0, help="slope of --terrain slope, uphill north")
    parser.add_argument(
        "--base-index", type=int, default=1, help="the base Cobot (reversed propellers), default 1"
    )
    parser.add_argument(
        "--speed", type=float, default=1.0, help="simulation speed x real time; 0 = as fast as possible"
    )
    parser.add_argument(
        "--lockstep", action="store_true", help="advance only as the API clients answer TIMESYNC"
    )
    parser.add_argument(
        "--lockstep-timeout", type=float, default=1.0, help="wall seconds before free-running"
    )
    parser.add_argument(
        "--lockstep-start-timeout", type=float, default=10.0, help="same, before the first reply"
    )
    parser.add_argument(
        "--lockstep-resend",
        type=float,
        default=0.05,
        help="wall seconds before a TIMESYNC that got no reply is sent again (a lost one costs this)",
    )
    parser.add_argument("--seed", type=int, default=0, help="sensor noise seed")
    sg = parser.add_argument_group("MAVLink 2 signing (docs/px4_emulation.md#signing)")
    sg.add_argument(
        "--key",
        type=Path,
        metavar="FILE",
        help="key for every link (32 bytes or 64 hex; shapeshifter keygen)",
    )
    sg.add_argument("--api-key", type=Path, metavar="FILE", help="key for the API links (overrides --key)")
    sg.add_argument("--gcs-key", type=Path, metavar="FILE", help="key for the GCS links (overrides --key)")
    sg.add_argument(
        "--accept-unsigned",
        choices=LINK_KINDS,
        action="append",
        default=[],
        help="a signed link kind that also takes unsigned frames (api: for MAVSDK, which cannot sign)",
    )
    sg.add_argument(
        "--signing-state",
        type=Path,
        metavar="FILE",
        help="timestamps kept across restarts (default KEY.sitl.state)",
    )
    parser.add_argument(
        "--duration", type=float, default=None, help="stop after this much simulated time [s]"
    )
    parser.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1)")
    parser.add_argument("--remote-host", default="127.0.0.1", help="where the default remotes are")
    parser.add_argument("--api-bind-base", type=int, default=14580)
    parser.add_argument("--api-remote-base", type=int, default=14540)
    parser.add_argument("--gcs-bind-base", type=int, default=18570)
    parser.add_argument("--gcs-remote-port", type=int, default=14550)
    parser.add_argument("--api-bind-ports", type=_ports, help="per-Cobot list, overrides --api-bind-base")
    parser.add_argument("--api-remote-ports", type=_ports, help="per-Cobot list, overrides --api-remote-base")
    parser.add_argument("--gcs-bind-ports", type=_ports, help="per-Cobot list, overrides --gcs-bind-base")
    parser.add_argument(
        "--no-gcs-link", action="store_true", help="no GCS link (the companion routes the GCS)"
    )
    parser.add_argument(
        "--stats-interval", type=float, default=0.0, help="print the counters as JSON every S wall seconds"
    )
    parser.add_argument(
        "--param",
        type=_param,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="set a vehicle parameter of every Cobot at boot (as PX4 SITL's startup script), repeatable",
    )
    parser.add_argument("--log-level", default="WARNING", help="logging level (default WARNING)")
    parser.add_argument(
        "--parent-fd",
        type=int,
        default=None,
        metavar="FD",
        help="stop within 2 s once this pipe's write end closes (the launcher's parent pipe; "
        "default $SHAPESHIFTER_PARENT_FD, set by shapeshifter.children)",
    )


LINK_KINDS = ("api", "gcs")
LINK_IDS = {"gcs": 0, "api": 1}  # as PX4 SITL: mavlink instance 0 serves the GCS, 1 the API/offboard


@dataclass
class SitlSigning:
    """The keys per link kind and the one signing state of this process."""

    state: SigningState
    keys: dict[str, bytes]
    accept_unsigned: frozenset[str]

    def link(self, kind: str, name: str) -> LinkSigning | None:
        key = self.keys.get(kind)
        if key is None:
            return None
        return LinkSigning(
            key, LINK_IDS[kind], self.state, accept_unsigned=kind in self.accept_unsigned, name=name
        )


def signing_from_args(args: argparse.Namespace) -> SitlSigning | None:
    """Keys read and the state loaded and written once (ValueError / OSError with the reason)."""
    paths = {k: getattr(args, f"{k}_key") or args.key for k in LINK_KINDS}
    keys = {k: load_key(p) for k, p in paths.items() if p is not None}
    for kind in args.accept_unsigned:
        if kind not in keys:
            raise ValueError(
                f"--accept-unsigned {kind}: the {kind} links have no key (give --key or --{kind}-key)"
            )
    if not keys:
        if args.signing_state is not None:
            raise ValueError("--signing-state needs a key (--key, --api-key or --gcs-key)")
        return None
    first = next(p for p in (args.key, args.api_key, args.gcs_key) if p is not None)
    state = SigningState(args.signing_state or default_state_path(first, "sitl"))
    state.check_writable()
    return SitlSigning(state.start_autosave(), keys, frozenset(args.accept_unsigned))


def port_list(explicit: list[int] | None, base: int, n: int, what: str) -> list[int]:
    """Cobot N's port: ``explicit[N]``, else ``base + N`` (PX4 SITL's instance numbering)."""
    if explicit is None:
        return [base + i for i in range(n)]
    if len(explicit) != n:
        raise ValueError(f"{what}: {len(explicit)} ports for {n} Cobots")
    return explicit


def _bind(host: str, port: int) -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 1 << 20)
    try:
        s.bind((host, port))
    except OSError:
        s.close()
        raise
    return s


def build(
    args: argparse.Namespace, signing: SitlSigning | None = None
) -> tuple[World, list[Vehicle], SimLoop]:
    """World, vehicles (with bound sockets, signed links with ``signing``) and loop from options."""
    cfg = load_airframe(args.world, args.overrides)
    n = args.cobots
    if not 1 <= n <= 16:
        raise ValueError(f"--cobots must be in 1..16, got {n}")
    world = World(
        cfg,
        terrain=terrain_by_name(args.terrain, args.slope_deg),
        cobot_count=n,
        seed=args.seed,
        base_index=args.base_index if n >= 2 else 1,
        top_index=(0 if args.base_index != 0 else 1) if n >= 2 else 0,
    )
    api_bind = port_list(args.api_bind_ports, args.api_bind_base, n, "--api-bind-ports")
    api_remote = port_list(args.api_remote_ports, args.api_remote_base, n, "--api-remote-ports")
    gcs_bind = port_list(args.gcs_bind_ports, args.gcs_bind_base, n, "--gcs-bind-ports")
    vehicles = []
    for i in range(n):
        name = f"cobot{i}-api"
        api = UdpMavLink(
            _bind(args.host, api_bind[i]),
            (args.remote_host, api_remote[i]),
            i + 1,
            1,
            name,
            signing=signing.link("api", name) if signing else None,
        )
        gcs = None
        if not args.no_gcs_link:
            name = f"cobot{i}-gcs"
            gcs = UdpMavLink(
                _bind(args.host, gcs_bind[i]),
                (args.remote_host, args.gcs_remote_port),
                i + 1,
                1,
                name,
                signing=signing.link("gcs", name) if signing else None,
            )
        reversed_spin = n >= 2 and i == world.base_index
        vehicles.append(
            Vehicle(world, i, cfg, api, gcs, reversed_spin=reversed_spin, extra_params=dict(args.param))
        )
    opts = LoopOptions(
        speed=args.speed,
        lockstep=args.lockstep,
        lockstep_timeout_s=args.lockstep_timeout,
        lockstep_start_timeout_s=args.lockstep_start_timeout,
        lockstep_resend_s=args.lockstep_resend,
    )
    return world, vehicles, SimLoop(world, vehicles, opts)


def describe(vehicles: Sequence[Vehicle], args: argparse.Namespace) -> dict[str, Any]:
    cobots = []
    for v in vehicles:
        d: dict[str, Any] = {
            "index": v.index,
            "sysid": v.sysid,
            "base": v.reversed_spin,
            "api_bind": v.api.local_port,
            "api_remote": v.api.default_remote[1] if v.api.default_remote else None,
            "api_signed": v.api.signing is not None,
        }
        if v.gcs is not None:
            d["gcs_bind"] = v.gcs.local_port
            d["gcs_remote"] = v.gcs.default_remote[1] if v.gcs.default_remote else None
            d["signed"] = v.gcs.signing is not None
        cobots.append(d)
    return {
        "event": "ready",
        "world": args.world,
        "speed": args.speed,
        "lockstep": args.lockstep,
        "cobots": cobots,
    }


def counters(
    world: World, vehicles: Sequence[Vehicle], loop: SimLoop, event: str = "stopped"
) -> dict[str, Any]:
    return {
        "event": event,
        "t_s": round(world.t_s, 3),
        "loop": loop.stats.as_dict(),
        "world": world.counters,
        "vehicles": [
            {
                "sysid": v.sysid,
                "vehicle": dict(v.counters),
                "motors": {
                    "accepted": v.motors.accepted,
                    "lost": v.motors.lost,
                    "timeouts": v.motors.timeouts,
                },
                "links": {lk.name: dict(lk.counters) for lk in v.links},
                "signing": {lk.name: lk.signing.stats.as_dict() for lk in v.links if lk.signing},
            }
            for v in vehicles
        ],
    }


def run(args: argparse.Namespace) -> int:
    logging.basicConfig(
        level=getattr(logging, str(args.log_level).upper(), logging.WARNING),
        format="%(asctime)s %(name)s %(levelname)s %(message)s",
        stream=sys.stderr,
    )
    if args.print_config:
        print(dump_effective(args.world, args.overrides))
        return 0
    signing = None
    try:
        signing = signing_from_args(args)
        world, vehicles, loop = build(args, signing)
    except (ConfigError, ValueError, OSError) as exc:  # SigningError is a ValueError
        if signing is not None:
            signing.state.close()
        print(f"shapeshifter sitl: {exc}", file=sys.stderr)
        return 2

    def _stop(signum: int, _frame: FrameType | None) -> None:
        loop.stop_requested = True

    signal.signal(signal.SIGINT, _stop)
    signal.signal(signal.SIGTERM, _stop)
    watch_parent(args.parent_fd, program="shapeshifter sitl")  # after the handlers: SIGTERM stops cleanly
    print(json.dumps(describe(vehicles, args)), flush=True)
    periodic = None
    if args.stats_interval > 0.0:
        periodic = (
            args.stats_interval,
            lambda: print(json.dumps(counters(world, vehicles, loop, "stats")), flush=True),
        )
    try:
        loop.run(args.duration, periodic)
    finally:
        print(json.dumps(counters(world, vehicles, loop)), flush=True)
        for v in vehicles:
            for lk in v.links:
                lk.close()
        if signing is not None:
            signing.state.close()
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``shapeshifter-sitl``: the SITL's own console script (the same as ``shapeshifter sitl``)."""
    return console_main("shapeshifter-sitl", __doc__ or "", add_arguments, run, argv)


if __name__ == "__main__":
    sys.exit(main())
