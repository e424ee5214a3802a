"""No mission for a Cobot while the pair is docked: the GCS's requests that would start a Cobot's
mission are answered by the companion instead of forwarded.

While the pair is anything but SINGLE_FLIGHT (docking, docked, rolling, undocking) a Cobot in
AUTO.MISSION would fly off its partner or fight the procedure that holds its rotors. Refused:
MISSION_COUNT of a mission (MAV_MISSION_TYPE_MISSION; a fence or rally upload flies nothing and
passes), MISSION_SET_CURRENT, and the commands that start one (COMMAND_LONG or COMMAND_INT
MAV_CMD_DO_SET_MODE AUTO.MISSION, MAV_CMD_MISSION_START, MAV_CMD_DO_SET_MISSION_CURRENT; SET_MODE
AUTO.MISSION), and MAV_CMD_DO_ORBIT, a flight task the vehicle runs on its own as it runs a
mission. The answer comes in the Cobot's name as its onboard computer (sysid of the Cobot, compid
MAV_COMP_ID_ONBOARD_COMPUTER: its own sequence, so no GCS counts it as a gap in the autopilot's),
so a GCS waiting on that vehicle's transaction gets it: MISSION_ACK
MAV_MISSION_DENIED (of the request's mission type), or COMMAND_ACK MAV_RESULT_DENIED, each after a
STATUSTEXT with the reason. SET_MODE has no ack: the STATUSTEXT alone. A request to every system
(target 0) is refused for each Cobot. ``refusal`` is pure; ``MissionGate`` packs the answers.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from companion.px4.messages import Encoder
from mavlink_dialect import px4_modes
from mavlink_dialect.generated import shapeshifter as d

from .state import PairConfig

GATED_MSGIDS = frozenset(
    {
        d.MAVLINK_MSG_ID_MISSION_COUNT,
        d.MAVLINK_MSG_ID_MISSION_SET_CURRENT,
        d.MAVLINK_MSG_ID_COMMAND_LONG,
        d.MAVLINK_MSG_ID_COMMAND_INT,
        d.MAVLINK_MSG_ID_SET_MODE,
    }
)
# An orbit is a flight task the vehicle runs on its own as a mission is: refused alike.
_STARTING_COMMANDS = frozenset(
    {d.MAV_CMD_MISSION_START, d.MAV_CMD_DO_SET_MISSION_CURRENT, d.MAV_CMD_DO_ORBIT}
)
_AUTO_MISSION = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_MISSION)


def starts_mission(msg: Any) -> bool:
    """Would this GCS message start, or move, a Cobot's mission?"""
    mid = msg._header.msgId
    if mid == d.MAVLINK_MSG_ID_MISSION_COUNT:
        return bool(msg.mission_type == d.MAV_MISSION_TYPE_MISSION)
    if mid == d.MAVLINK_MSG_ID_MISSION_SET_CURRENT:
        return True
    if mid == d.MAVLINK_MSG_ID_SET_MODE:
        return bool(msg.custom_mode == _AUTO_MISSION)
    if mid in (d.MAVLINK_MSG_ID_COMMAND_LONG, d.MAVLINK_MSG_ID_COMMAND_INT):
        if msg.command in _STARTING_COMMANDS:
            return True
        if msg.command == d.MAV_CMD_DO_SET_MODE:
            main, sub = int(msg.param2), int(msg.param3)
            return main == px4_modes.MAIN_AUTO and sub == px4_modes.SUB_AUTO_MISSION
    return False


def refusal(msg: Any, config: PairConfig, cobot_sysids: Sequence[int]) -> tuple[tuple[int, ...], str] | None:
    """(the Cobots refused, the reason), or None when the message may pass."""
    if config == PairConfig.SINGLE_FLIGHT or not starts_mission(msg):
        return None
    target = getattr(msg, "target_system", 0)
    refused = tuple(cobot_sysids) if target == 0 else (target,) if target in cobot_sysids else ()
    if not refused:
        return None
    return refused, f"mission refused: the pair is {config.name}; undock first (undock, then fly the mission)"


class MissionGate:
    """Answers in each Cobot's name (its onboard computer), with one encoder per Cobot."""

    def __init__(self, cobot_sysids: Sequence[int], compid: int = d.MAV_COMP_ID_ONBOARD_COMPUTER) -> None:
        self.cobot_sysids = tuple(cobot_sysids)
        self._enc = {s: Encoder(s, compid) for s in self.cobot_sysids}
        self.refused = 0

    def check(self, msg: Any, config: PairConfig) -> list[bytes] | None:
        """The frames that answer a refused request (for the GCS), or None: forward it."""
        found = refusal(msg, config, self.cobot_sysids)
        if found is None:
            return None
        sysids, reason = found
        self.refused += 1
        gcs_sys, gcs_comp = msg._header.srcSystem, msg._header.srcComponent
        mid = msg._header.msgId
        frames: list[bytes] = []
        for sysid in sysids:
            enc = self._enc[sysid]
            frames += enc.statustext(reason, d.MAV_SEVERITY_WARNING)
            if mid in (d.MAVLINK_MSG_ID_MISSION_COUNT, d.MAVLINK_MSG_ID_MISSION_SET_CURRENT):
                mission_type = getattr(msg, "mission_type", d.MAV_MISSION_TYPE_MISSION)
                frames.append(enc.mission_ack(gcs_sys, gcs_comp, d.MAV_MISSION_DENIED, mission_type))
            elif mid in (d.MAVLINK_MSG_ID_COMMAND_LONG, d.MAVLINK_MSG_ID_COMMAND_INT):
                frames.append(enc.command_ack(msg.command, d.MAV_RESULT_DENIED, gcs_sys, gcs_comp))
        return frames
