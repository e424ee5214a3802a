"""PX4 flight modes as they travel in MAVLink: custom_mode = main_mode << 16 | sub_mode << 24.

Main modes: MANUAL 1, ALTCTL 2, POSCTL 3, AUTO 4, ACRO 5, OFFBOARD 6, STABILIZED 7;
AUTO sub modes: READY 1, TAKEOFF 2, LOITER 3, MISSION 4, RTL 5, LAND 6 (px4_custom_mode.h).
The emulated vehicle flies the modes in ``FlightMode``; the rest decode (so that a request for
them is answered with a reason) but are refused: they need manual input (RC).
"""

from __future__ import annotations

from enum import Enum

from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.px4_modes import (
    MAIN_ACRO,
    MAIN_ALTCTL,
    MAIN_AUTO,
    MAIN_MANUAL,
    MAIN_OFFBOARD,
    MAIN_POSCTL,
    MAIN_STABILIZED,
    SUB_AUTO_LAND,
    SUB_AUTO_LOITER,
    SUB_AUTO_MISSION,
    SUB_AUTO_READY,
    SUB_AUTO_RTL,
    SUB_AUTO_TAKEOFF,
    split_custom_mode,
)
from mavlink_dialect.px4_modes import custom_mode as encode_custom_mode

SUB_POSCTL_ORBIT = 1  # px4_custom_mode.h PX4_CUSTOM_SUB_MODE_POSCTL_ORBIT

__all__ = [
    "MAIN_ACRO",
    "MAIN_ALTCTL",
    "MAIN_AUTO",
    "MAIN_MANUAL",
    "MAIN_OFFBOARD",
    "MAIN_POSCTL",
    "MAIN_STABILIZED",
    "SUB_AUTO_LAND",
    "SUB_AUTO_LOITER",
    "SUB_AUTO_MISSION",
    "SUB_AUTO_READY",
    "SUB_AUTO_RTL",
    "SUB_AUTO_TAKEOFF",
    "FlightMode",
    "base_mode",
    "decode_custom_mode",
    "encode_custom_mode",
    "known",
    "lookup",
    "mode_name",
]


class FlightMode(Enum):
    """The modes this vehicle flies, with their (main, sub) PX4 encoding."""

    HOLD = (MAIN_AUTO, SUB_AUTO_LOITER)
    TAKEOFF = (MAIN_AUTO, SUB_AUTO_TAKEOFF)
    LAND = (MAIN_AUTO, SUB_AUTO_LAND)
    RTL = (MAIN_AUTO, SUB_AUTO_RTL)
    OFFBOARD = (MAIN_OFFBOARD, 0)
    MISSION = (MAIN_AUTO, SUB_AUTO_MISSION)
    ORBIT = (MAIN_POSCTL, SUB_POSCTL_ORBIT)  # entered by MAV_CMD_DO_ORBIT only

    @property
    def custom_mode(self) -> int:
        main, sub = self.value
        return encode_custom_mode(main, sub)


_NAMES = {
    (MAIN_MANUAL, 0): "MANUAL",
    (MAIN_ALTCTL, 0): "ALTCTL",
    (MAIN_POSCTL, 0): "POSCTL",
    (MAIN_POSCTL, SUB_POSCTL_ORBIT): "POSCTL.ORBIT",
    (MAIN_ACRO, 0): "ACRO",
    (MAIN_STABILIZED, 0): "STABILIZED",
    (MAIN_AUTO, SUB_AUTO_READY): "AUTO.READY",
    (MAIN_AUTO, SUB_AUTO_MISSION): "AUTO.MISSION",
    (MAIN_AUTO, SUB_AUTO_TAKEOFF): "AUTO.TAKEOFF",
    (MAIN_AUTO, SUB_AUTO_LOITER): "AUTO.LOITER",
    (MAIN_AUTO, SUB_AUTO_RTL): "AUTO.RTL",
    (MAIN_AUTO, SUB_AUTO_LAND): "AUTO.LAND",
    (MAIN_OFFBOARD, 0): "OFFBOARD",
}


decode_custom_mode = split_custom_mode


def mode_name(main: int, sub: int) -> str:
    return _NAMES.get((main, sub), f"main {main} sub {sub}")


def lookup(main: int, sub: int) -> FlightMode | None:
    """The flown mode for a requested (main, sub); None for modes this vehicle does not fly."""
    for m in FlightMode:
        if m.value == (main, sub):
            return m
    if main == MAIN_OFFBOARD:
        return FlightMode.OFFBOARD
    return None


def known(main: int, sub: int) -> bool:
    """A mode PX4 has (it may still be refused here); unknown ones are DENIED."""
    return (main, sub) in _NAMES or main in (
        MAIN_MANUAL,
        MAIN_ALTCTL,
        MAIN_POSCTL,
        MAIN_ACRO,
        MAIN_STABILIZED,
    )


def base_mode(mode: FlightMode, armed: bool) -> int:
    """HEARTBEAT base_mode as PX4's commander fills it (custom mode enabled, armed flag, ...)."""
    flags = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    if armed:
        flags |= mavlink.MAV_MODE_FLAG_SAFETY_ARMED
    # every flown mode is an auto/offboard mode: auto, guided and stabilized, as PX4 reports them
    flags |= (
        mavlink.MAV_MODE_FLAG_AUTO_ENABLED
        | mavlink.MAV_MODE_FLAG_GUIDED_ENABLED
        | mavlink.MAV_MODE_FLAG_STABILIZE_ENABLED
    )
    return int(flags)
