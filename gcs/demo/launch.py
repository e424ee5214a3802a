"""How the demo starts its children: ports, command lines, and what their counters say at the end.

The companion on two free UDP ports (picked by binding port 0; retried if another process takes
one first), sending to the GCS's port, and the SITL at the same time (their start-ups overlap; the
SITL asks for lockstep until the companion answers), whose API links bind ports the OS picks and
send to the companion's. Both in lockstep, with PX4's default parameters (the GCS streams
nothing during the mission: its `goto` is a MAV_CMD_DO_REPOSITION that the vehicle flies on its own
clock), and both get a backstop duration.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import socket
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .processes import Child, ChildError, ChildProcesses

TERRAIN = "sotra-flank"
SYSIDS = (1, 2)  # Cobot 0 (the top) and Cobot 1 (the base), as the SITL numbers them
ROOT = Path(__file__).resolve().parents[2]


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _config_args(args: argparse.Namespace) -> list[str]:
    out = ["--world", args.world]
    for item in args.overrides:
        out += ["--set", item]
    return out


def _signing_args(args: argparse.Namespace, out: Path, program: str) -> list[str]:
    """``--key`` for a child, its signing state in the output folder (not beside the key)."""
    key = getattr(args, "key", None)
    if key is None:
        return []
    return ["--key", str(key), "--signing-state", str(out / f"{program}.signing.state")]


def start_children(
    children: ChildProcesses,
    args: argparse.Namespace,
    gcs_port: int,
    out: Path,
    sim_limit_s: float,
    via: Callable[[list[int]], list[int]] | None = None,
    companion_args: Sequence[str] = (),
    sitl_args: Sequence[str] = (),
    terrain: str = TERRAIN,
) -> None:
    """The companion (on two free ports, retried if another process takes one first) and the SITL,
    started together so that their start-ups overlap (with ``via``: the SITL once the companion is
    ready).

    ``via`` maps the companion's two Cobot ports to the ports the SITL's API links send to
    (default: the same): a test puts fault-injection proxies (``sitl_models.netem``) between.
    ``companion_args`` and ``sitl_args`` are appended to each command line (``shapeshifter
    campaign`` varies the approach speed through them). ``terrain``: the SITL's (a mission file's
    ``[mission] terrain``)."""
    py = sys.executable

    def sitl_argv(ports: list[int]) -> list[str]:
        return [
            py, "-m", "sitl_models.cli", *_config_args(args), "--cobots", "2", "--terrain", terrain,
            "--seed", str(args.seed), "--lockstep", "--speed", "1", "--no-gcs-link",
            "--host", "127.0.0.1", "--remote-host", "127.0.0.1",
            "--api-bind-ports", "0,0", "--api-remote-ports", ",".join(str(p) for p in ports),
            "--duration", f"{sim_limit_s:.0f}", *sitl_args, *_signing_args(args, out, "sitl"),
        ]  # fmt: skip

    sitl: Child | None = None
    for attempt in range(3):
        p0, p1 = free_udp_port(), free_udp_port()
        argv = [
            py, "-m", "shapeshifter.cli", "companion", *_config_args(args),
            "--cobot0", f"udpin:127.0.0.1:{p0}", "--cobot1", f"udpin:127.0.0.1:{p1}",
            "--gcs", f"udpout:127.0.0.1:{gcs_port}", "--lockstep",
            "--duration", f"{args.wall_limit_s + 120.0:.0f}",  # a backstop if the demo is SIGKILLed
            "--stats", str(out / "logs" / "companion_stats.json"), *companion_args,
            *_signing_args(args, out, "companion"),
        ]  # fmt: skip
        try:
            companion = children.spawn("companion", argv)
            if via is None:  # both start together (the SITL asks for lockstep until the companion answers)
                sitl = children.spawn("sitl", sitl_argv([p0, p1]))
            children.wait_ready(companion, lambda line: line.startswith("shapeshifter companion: sysid"))
            break
        except ChildError:
            children.stop_all()
            children.children.clear()
            sitl = None
            if attempt == 2:
                raise
    if sitl is None:  # proxies between: they need the companion's ports first
        sitl = children.spawn("sitl", sitl_argv(via([p0, p1]) if via is not None else [p0, p1]))
    # The first run after a change of the physics compiles it with numba (10-40 s).
    children.wait_ready(sitl, lambda line: '"event": "ready"' in line, timeout_s=180.0)


def process_info(children: ChildProcesses, out: Path) -> dict[str, Any]:
    info: dict[str, Any] = {}
    for child in children.children:
        entry: dict[str, Any] = {"pid": child.pid, "exit_code": child.exit_code, "killed": child.killed}
        for line in child.lines:
            if child.name == "sitl" and '"event": "stopped"' in line:
                with contextlib.suppress(ValueError, KeyError):
                    entry["loop"] = json.loads(line)["loop"]
        info[child.name] = entry
    stats = out / "logs" / "companion_stats.json"
    if stats.exists() and "companion" in info:
        try:
            ctl = json.loads(stats.read_text())["controller"]
            info["companion"]["controller"] = {k: v for k, v in ctl.items() if not isinstance(v, list | dict)}
        except (ValueError, KeyError):
            pass
    return info
