"""Plans and missions on one Cobot: QGroundControl ``.plan`` files through the mission protocol.

``plan upload FILE [sysid]`` uploads the plan's mission, geofence and rally points (each part
replaces what the vehicle holds: an empty part is cleared), ``plan download [sysid] [FILE]``
reads the three back (and writes them as a ``.plan``), ``plan clear [sysid]`` clears them;
``mission start|pause [sysid]`` is MAV_CMD_DO_SET_MODE AUTO.MISSION / AUTO.LOITER, as MAVSDK's
``start_mission``/``pause_mission``. Without a sysid the one Cobot heard is meant (with several,
the command asks which). The protocol: ``gcs/session/mission_protocol.py``.
"""

from __future__ import annotations

from pathlib import Path

from gcs.plan.items import FENCE, MISSION, MISSION_TYPE_NAMES, RALLY, MissionItem
from gcs.plan.plan_file import Plan, PlanError, load_plan, plan_from_items, write_plan
from gcs.session import mission_protocol as protocol
from gcs.session.mission_protocol import MissionRefusedError, MissionTimeoutError, MissionTransferError
from gcs.session.result import NO_ACK
from gcs.session.session import CommandResult, GcsSession, refused
from mavlink_dialect import px4_modes
from mavlink_dialect.generated import shapeshifter as mavlink

from .cobot_commands import set_mode
from .limits import with_plan_fence
from .table import Param, register

PARTS = (MISSION, FENCE, RALLY)


def _target(session: GcsSession, name: str, text: str) -> int | CommandResult:
    """The Cobot ``text`` names, or the one Cobot heard when it is empty; a refusal otherwise."""
    with session.locked():
        known = sorted(session.fleet.cobots)
    heard = ", ".join(str(k) for k in known) or "none yet"
    if not text:
        if len(known) == 1:
            return known[0]
        return refused(name, "-", f"which Cobot? (heard: {heard})")
    try:
        sysid = int(text)
    except ValueError:
        return refused(name, "-", f"a Cobot's sysid, got {text!r}")
    if sysid not in known:
        return refused(name, f"{sysid}/1", f"no Cobot {sysid} heard (heard: {heard})")
    return sysid


def _failed(name: str, sysid: int, exc: MissionTransferError, done: str) -> CommandResult:
    result = NO_ACK if isinstance(exc, MissionTimeoutError) else mavlink.MAV_RESULT_FAILED
    if isinstance(exc, MissionRefusedError) and exc.result == mavlink.MAV_MISSION_DENIED:
        result = mavlink.MAV_RESULT_DENIED
    reason = str(exc) + (f"; done before: {done}" if done else "")
    return CommandResult(name, f"{sysid}/1", False, result, reason)


def _count(n: int, mission_type: int) -> str:
    return f"{n} {MISSION_TYPE_NAMES[mission_type]} item{'s' if n != 1 else ''}"


def upload_plan(session: GcsSession, sysid: int, plan: Plan, name: str = "plan upload") -> CommandResult:
    """Upload every part of ``plan`` to Cobot ``sysid`` (an empty part clears that part)."""
    done: list[str] = []
    for part in PARTS:
        items = plan.items(part)
        try:
            if items:
                protocol.upload(session, sysid, items, part)
            else:
                protocol.clear(session, sysid, part)
        except MissionTransferError as exc:
            return _failed(name, sysid, exc, ", ".join(done))
        done.append(_count(len(items), part))
    session.limits = with_plan_fence(session.limits, plan, session.fleet.origin)  # goto checks it too
    return CommandResult(name, f"{sysid}/1", True, mavlink.MAV_RESULT_ACCEPTED, ", ".join(done))


def fly_plan(session: GcsSession, sysid_text: str, plan: Plan, start: bool) -> CommandResult:
    """A mission file's plan step: upload ``plan`` to the Cobot, then (``start``) AUTO.MISSION."""
    name = f"plan {Path(plan.source).name}"
    sysid = _target(session, name, sysid_text)
    if isinstance(sysid, CommandResult):
        return sysid
    res = upload_plan(session, sysid, plan, name)
    if not res.accepted or not start:
        return res
    started = mission(session, "start", str(sysid), "")
    reason = f"{res.reason}; {started}"
    return CommandResult(name, res.target, started.accepted, started.result, reason, started.attempts)


def download_plan(session: GcsSession, sysid: int) -> Plan:
    """The plan Cobot ``sysid`` holds (its mission, fence and rally items); raises
    MissionTransferError or PlanError."""
    parts: dict[int, tuple[MissionItem, ...]] = {}
    for part in PARTS:
        parts[part] = protocol.download(session, sysid, part)
    return plan_from_items(parts[MISSION], parts[FENCE], parts[RALLY], source=f"Cobot {sysid}")


@register(
    "plan",
    "QGroundControl plans: 'upload FILE [sysid]', 'download [sysid] [FILE]', 'clear [sysid]', 'show FILE'",
    False,
    Param("action", str),
    Param("first", str, "", "upload: the .plan file; download, clear: the Cobot"),
    Param("second", str, "", "upload: the Cobot; download: the file to write"),
)
def plan(session: GcsSession, action: str, first: str, second: str) -> CommandResult:
    name = f"plan {action}"
    if action == "upload":
        if not first:
            return refused(name, "-", "which .plan file? usage: plan upload FILE [sysid]")
        try:
            loaded = load_plan(first)
        except PlanError as exc:
            return refused(name, "-", str(exc))
        sysid = _target(session, name, second)
        if isinstance(sysid, CommandResult):
            return sysid
        return upload_plan(session, sysid, loaded, name)
    if action == "show":
        try:
            shown = load_plan(first)
        except PlanError as exc:
            return refused(name, "-", str(exc))
        items = "; ".join(
            f"{i} {it.label}" + (f" {it.z:g} m" if it.is_global else "") for i, it in enumerate(shown.mission)
        )
        return CommandResult(name, "-", True, mavlink.MAV_RESULT_ACCEPTED, f"{shown.summary()}: {items}")
    if action in ("download", "clear"):
        sysid = _target(session, name, first)
        if isinstance(sysid, CommandResult):
            return sysid
        if action == "clear":
            for part in PARTS:
                try:
                    protocol.clear(session, sysid, part)
                except MissionTransferError as exc:
                    return _failed(name, sysid, exc, "")
            return CommandResult(
                name, f"{sysid}/1", True, mavlink.MAV_RESULT_ACCEPTED, "mission, fence, rally cleared"
            )
        try:
            got = download_plan(session, sysid)
        except MissionTransferError as exc:
            return _failed(name, sysid, exc, "")
        except PlanError as exc:
            return CommandResult(name, f"{sysid}/1", False, mavlink.MAV_RESULT_FAILED, str(exc))
        reason = got.summary()
        if second:
            try:
                write_plan(got, second)
            except OSError as exc:
                return CommandResult(
                    name, f"{sysid}/1", False, mavlink.MAV_RESULT_FAILED, f"{second}: {exc.strerror}"
                )
            reason += f"; written to {Path(second)}"
        return CommandResult(name, f"{sysid}/1", True, mavlink.MAV_RESULT_ACCEPTED, reason)
    return refused(name, "-", f"'{action}' is none of upload, download, clear, show")


@register(
    "mission",
    "fly the uploaded mission ('start [N]': AUTO.MISSION), hold ('pause [N]': AUTO.LOITER), "
    "or go on from item SEQ ('current SEQ [N]': MISSION_SET_CURRENT)",
    False,
    Param("action", str),
    Param("first", str, "", "start, pause: the Cobot (default: the one heard); current: the item"),
    Param("second", str, "", "current: the Cobot"),
)
def mission(session: GcsSession, action: str, first: str, second: str) -> CommandResult:
    name = f"mission {action}"
    modes = {
        "start": (px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_MISSION),
        "pause": (px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER),
    }
    if action == "current":
        try:
            seq = int(first)
        except ValueError:
            return refused(name, "-", f"which item? usage: mission current SEQ [sysid], got {first!r}")
        target = _target(session, name, second)
        if isinstance(target, CommandResult):
            return target
        try:
            protocol.set_current(session, target, seq)
        except MissionTransferError as exc:
            return _failed(name, target, exc, "")
        return CommandResult(name, f"{target}/1", True, mavlink.MAV_RESULT_ACCEPTED, f"item {seq} is current")
    if action not in modes:
        return refused(
            name, "-", f"'{action}' is none of start, pause, current (a mission file: mission FILE.toml)"
        )
    target = _target(session, name, first)
    if isinstance(target, CommandResult):
        return target
    return set_mode(session, target, name, *modes[action])
