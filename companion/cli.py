"""``shapeshifter companion``: bridge both Cobots and the GCS, run the pair's controllers.

Defaults match the SITL (and PX4 SITL): Cobot sysid 1 on ``udpin:0.0.0.0:14540``, Cobot sysid 2
on ``udpin:0.0.0.0:14541``, the GCS at ``udpout:127.0.0.1:14550``. On hardware give serial links,
e.g. ``--cobot0 /dev/ttyAMA0,921600``. The companion's own sysid/compid default to 191/191.

MAVLink 2 signing per link: ``--key FILE`` for all three, ``--cobot-key`` / ``--gcs-key`` to give
the Cobot side and the GCS side their own key; link ids 0 (cobot0), 1 (cobot1), 2 (gcs).
``--accept-unsigned LINK`` lets a signed link take unsigned frames too; timestamps and streams
persist in ``--signing-state`` (default ``KEY.companion.state``). See docs/companion.md#signing.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import signal
import sys
from collections.abc import Sequence
from pathlib import Path
from types import FrameType

from companion.airframe.cli import add_config_arguments, console_main
from companion.airframe.loader import ConfigError, dump_effective, load_airframe
from companion.bridge.links import LinkError, open_link
from companion.control.roll_control import RollGains
from companion.control.safety import WatchdogLimits
from companion.pair.procedures import DockingParams
from companion.pair.state import Guards
from mavlink_dialect.signing import LinkSigning, SigningState, default_state_path
from mavlink_dialect.signing_key import load_key
from shapeshifter.parent_watch import watch_parent

from .mainloop import Clock, Companion, VehicleClock, WallClock
from .settings import MOTOR_MSG_DIALECT, MOTOR_MSG_LEGACY, CompanionSettings


def _vec3(text: str) -> tuple[float, float, float]:
    parts = [float(p) for p in text.split(",")]
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected three comma-separated numbers, got {text!r}")
    return (parts[0], parts[1], parts[2])


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser)
    g = parser.add_argument_group("links (pymavlink connection strings)")
    g.add_argument(
        "--cobot0", default="udpin:0.0.0.0:14540", help="link to Cobot index 0 (default %(default)s)"
    )
    g.add_argument(
        "--cobot1", default="udpin:0.0.0.0:14541", help="link to Cobot index 1 (default %(default)s)"
    )
    g.add_argument("--gcs", default="udpout:127.0.0.1:14550", help="link to the GCS (default %(default)s)")
    g.add_argument("--cobot-sysids", default="1,2", help="sysids of Cobot 0 and 1 (default %(default)s)")
    g.add_argument("--sysid", type=int, default=191, help="the companion's own sysid (default 191)")
    g.add_argument("--compid", type=int, default=191, help="the companion's compid (default 191)")
    s = parser.add_argument_group("MAVLink 2 signing (docs/companion.md#signing)")
    s.add_argument(
        "--key",
        type=Path,
        metavar="FILE",
        help="key for every link (32 bytes or 64 hex; shapeshifter keygen)",
    )
    s.add_argument(
        "--cobot-key", type=Path, metavar="FILE", help="key for both Cobot links (overrides --key)"
    )
    s.add_argument("--gcs-key", type=Path, metavar="FILE", help="key for the GCS link (overrides --key)")
    s.add_argument(
        "--accept-unsigned",
        choices=(*LINK_NAMES, "cobots"),
        action="append",
        default=[],
        help="a signed link that also takes unsigned frames (counted); repeatable",
    )
    s.add_argument(
        "--signing-state",
        type=Path,
        metavar="FILE",
        help="timestamps kept across restarts (default KEY.companion.state)",
    )
    r = parser.add_argument_group("pair")
    r.add_argument("--top", type=int, default=0, help="sysid of the top Cobot (default: Cobot 0's)")
    r.add_argument("--base", type=int, default=0, help="sysid of the base Cobot (default: Cobot 1's)")
    r.add_argument("--imu", type=int, default=0, help="sysid whose IMU leads the rolling controller")
    r.add_argument(
        "--motor-message",
        choices=(MOTOR_MSG_DIALECT, MOTOR_MSG_LEGACY),
        default=MOTOR_MSG_DIALECT,
        help="SHAPESHIFTER_MOTOR_COMMAND, or SET_ACTUATOR_CONTROL_TARGET for PX4 <= 1.13",
    )
    r.add_argument(
        "--motor-echo-hz",
        type=float,
        default=25.0,
        help="copies of each Cobot's SHAPESHIFTER_MOTOR_COMMAND to the GCS, Hz per Cobot (0: off)",
    )
    r.add_argument("--kp", type=_vec3, help="PI proportional gains x,y,z [N m s/rad]")
    r.add_argument("--ki", type=_vec3, help="PI integral gains x,y,z [N m/rad]")
    r.add_argument("--offboard-rate", type=float, default=25.0, help="offboard setpoint rate, Hz (20-50)")
    r.add_argument("--battery-reserve", type=float, default=20.0, help="battery reserve for transitions, %%")
    r.add_argument("--max-speed", type=float, default=0.15, help="speed bound for dock/undock, m/s")
    r.add_argument(
        "--dock-descent-rate", type=float, default=0.2, help="the top's descent onto the base, m/s (0.2)"
    )
    r.add_argument(
        "--link-timeout",
        type=float,
        default=0.2,
        help="safety stop: a Cobot quiet while the other's IMU went on this long (its time), s",
    )
    r.add_argument(
        "--imu-timeout",
        type=float,
        default=0.2,
        help="safety stop: the leading IMU missing while the other's went on this long (its time), s",
    )
    r.add_argument(
        "--silence-timeout",
        type=float,
        default=2.0,
        help="safety stop: nothing from a Cobot (or its IMU) for this long on the companion's clock, s",
    )
    r.add_argument(
        "--rt-priority",
        type=int,
        metavar="N",
        help="run the main loop at real-time priority N (SCHED_FIFO, 1..99; needs CAP_SYS_NICE)",
    )
    t = parser.add_argument_group("time and output")
    t.add_argument(
        "--lockstep", action="store_true", help="run on vehicle time (HIGHRES_IMU), for a lockstep SITL"
    )
    t.add_argument("--duration", type=float, help="exit after this many seconds (wall time)")
    t.add_argument("--stats", type=Path, help="write counters (JSON) here on exit")
    t.add_argument(
        "--parent-fd",
        type=int,
        metavar="FD",
        help="stop within 2 s once this pipe's write end closes (the launcher's parent pipe; "
        "default $SHAPESHIFTER_PARENT_FD, set by shapeshifter.children)",
    )
    t.add_argument("-v", "--verbose", action="store_true")


LINK_NAMES = ("cobot0", "cobot1", "gcs")
LINK_IDS = {"cobot0": 0, "cobot1": 1, "gcs": 2}  # distinct per link: the streams we sign never collide


def signing_from_args(args: argparse.Namespace) -> tuple[SigningState | None, dict[str, LinkSigning]]:
    """The process's signing state (loaded and written once) and each signed link's signing."""
    paths = {
        "cobot0": args.cobot_key or args.key,
        "cobot1": args.cobot_key or args.key,
        "gcs": args.gcs_key or args.key,
    }
    keys = {name: load_key(p) for name, p in paths.items() if p is not None}
    accept = {n for a in args.accept_unsigned for n in (("cobot0", "cobot1") if a == "cobots" else (a,))}
    missing = sorted(accept - keys.keys())
    if missing:
        raise ValueError(
            f"--accept-unsigned {missing[0]}: that link has no key (--key, --cobot-key, --gcs-key)"
        )
    if not keys:
        if args.signing_state is not None:
            raise ValueError("--signing-state needs a key (--key, --cobot-key or --gcs-key)")
        return None, {}
    first = next(p for p in (args.key, args.cobot_key, args.gcs_key) if p is not None)
    state = SigningState(args.signing_state or default_state_path(first, "companion"))
    state.check_writable()
    links = {
        name: LinkSigning(key, LINK_IDS[name], state, accept_unsigned=name in accept, name=name)
        for name, key in keys.items()
    }
    return state.start_autosave(), links


def _sysid_index(sysids: tuple[int, int], sysid: int, default: int) -> int:
    if sysid == 0:
        return default
    if sysid not in sysids:
        raise ValueError(f"sysid {sysid} is not one of the Cobots {sysids}")
    return sysids.index(sysid)


def settings_from_args(args: argparse.Namespace, imu_default: int) -> CompanionSettings:
    sysids_list = [int(x) for x in str(args.cobot_sysids).split(",")]
    if len(sysids_list) != 2:
        raise ValueError("--cobot-sysids takes two sysids, e.g. 1,2")
    sysids = (sysids_list[0], sysids_list[1])
    gains = RollGains()
    gains = RollGains(
        kp_Nm_s_rad=args.kp or gains.kp_Nm_s_rad,
        ki_Nm_rad=args.ki or gains.ki_Nm_rad,
        integral_limit_Nm=gains.integral_limit_Nm,
    )
    top = _sysid_index(sysids, args.top, 0 if args.base == 0 else 1 - _sysid_index(sysids, args.base, 1))
    base = _sysid_index(sysids, args.base, 1 - top)
    return CompanionSettings(
        own_sysid=args.sysid,
        own_compid=args.compid,
        cobot_sysids=sysids,
        top_index=top,
        base_index=base,
        imu_index=_sysid_index(sysids, args.imu, imu_default),
        motor_message=args.motor_message,
        motor_echo_hz=args.motor_echo_hz,
        offboard_rate_hz=args.offboard_rate,
        gains=gains,
        guards=Guards(max_speed_m_s=args.max_speed, battery_reserve_pct=args.battery_reserve),
        watchdog=WatchdogLimits(
            link_timeout_s=args.link_timeout,
            imu_timeout_s=args.imu_timeout,
            silence_s=args.silence_timeout,
        ),
        docking=_docking(args.dock_descent_rate),
    )


def _docking(descent_rate_m_s: float) -> DockingParams:
    if not (0.0 < descent_rate_m_s <= 2.0):  # also refuses NaN
        raise ValueError(f"--dock-descent-rate must be in (0, 2] m/s, got {descent_rate_m_s}")
    return DockingParams(descent_rate_m_s=descent_rate_m_s)


def set_rt_priority(priority: int) -> str | None:
    """SCHED_FIFO at ``priority`` for this process; None, or why not (a message to act on)."""
    lo, hi = os.sched_get_priority_min(os.SCHED_FIFO), os.sched_get_priority_max(os.SCHED_FIFO)
    if not lo <= priority <= hi:
        return f"--rt-priority {priority}: SCHED_FIFO priorities are {lo}..{hi}"
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except PermissionError:
        return (
            f"--rt-priority {priority}: not permitted to use SCHED_FIFO (needs CAP_SYS_NICE, or an "
            f"RLIMIT_RTPRIO of at least {priority}: `ulimit -r {priority}`, or LimitRTPRIO={priority} "
            "in the systemd unit); run without --rt-priority to use the normal scheduler"
        )
    except OSError as exc:
        return f"--rt-priority {priority}: cannot set SCHED_FIFO: {exc.strerror}"
    return None


def run(args: argparse.Namespace) -> int:
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING, format="%(name)s: %(message)s"
    )
    if args.print_config:
        print(dump_effective(args.world, args.overrides))
        return 0
    try:
        cfg = load_airframe(args.world, args.overrides)
        settings = settings_from_args(args, cfg.cobot.imu_cobot_index)
        state, signing = signing_from_args(args)
    except (ConfigError, ValueError, OSError) as exc:  # SigningError is a ValueError
        print(f"shapeshifter companion: {exc}", file=sys.stderr)
        return 2
    links = []
    try:
        for name, spec in (("cobot0", args.cobot0), ("cobot1", args.cobot1), ("gcs", args.gcs)):
            links.append(open_link(spec, name, signing.get(name)))
    except LinkError as exc:
        for link in links:
            link.close()
        if state is not None:
            state.close()
        print(f"shapeshifter companion: {exc}", file=sys.stderr)
        return 2
    if args.rt_priority is not None:
        refused = set_rt_priority(args.rt_priority)
        if refused is not None:
            for link in links:
                link.close()
            print(f"shapeshifter companion: {refused}", file=sys.stderr)
            return 2
    clock: Clock = VehicleClock() if args.lockstep else WallClock()
    companion = Companion(links[:2], links[2], cfg, settings, clock)
    stop = {"flag": False}

    def _on_signal(signum: int, frame: FrameType | None) -> None:
        stop["flag"] = True

    signal.signal(signal.SIGTERM, _on_signal)
    signal.signal(signal.SIGINT, _on_signal)
    watch_parent(args.parent_fd, program="shapeshifter companion")  # after the handlers: a clean stop
    print(
        f"shapeshifter companion: sysid {settings.own_sysid}, Cobots {settings.cobot_sysids} on "
        f"{args.cobot0} / {args.cobot1}, GCS {args.gcs}"
        f"{' (signed: ' + ', '.join(signing) + ')' if signing else ''}"
        f"{', lockstep' if args.lockstep else ''}"
        f"{f', SCHED_FIFO {args.rt_priority}' if args.rt_priority is not None else ''}",
        file=sys.stderr,
        flush=True,
    )
    try:
        companion.run(lambda: stop["flag"], args.duration)
    finally:
        stats = companion.stats()
        companion.close()
        if state is not None:
            state.close()
        if args.stats:
            args.stats.write_text(json.dumps(stats, indent=2))
        print(json.dumps(stats), file=sys.stderr)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``shapeshifter-companion``: the companion's own console script (= ``shapeshifter companion``)."""
    return console_main("shapeshifter-companion", __doc__ or "", add_arguments, run, argv)


if __name__ == "__main__":
    sys.exit(main())
