"""PX4 flight modes as MAVLink carries them: ``custom_mode = main_mode << 16 | sub_mode << 24``.

The one encoding shared by the SITL vehicle (which reports and obeys modes), the companion (which
switches the Cobots to OFFBOARD and Hold) and the GCS (which names them for the operator); values
from PX4's ``px4_custom_mode.h``.

Names follow QGroundControl/MAVSDK ("POSCTL", "AUTO.LOITER", "OFFBOARD"). ``DO_SET_MODE`` takes
param1 = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, param2 = main mode, param3 = sub mode.
"""

from __future__ import annotations

MAIN_MANUAL = 1
MAIN_ALTCTL = 2
MAIN_POSCTL = 3
MAIN_AUTO = 4
MAIN_ACRO = 5
MAIN_OFFBOARD = 6
MAIN_STABILIZED = 7

SUB_AUTO_READY = 1
SUB_AUTO_TAKEOFF = 2
SUB_AUTO_LOITER = 3
SUB_AUTO_MISSION = 4
SUB_AUTO_RTL = 5
SUB_AUTO_LAND = 6
SUB_POSCTL_ORBIT = 1  # entered by MAV_CMD_DO_ORBIT, not by DO_SET_MODE

_MAIN_NAMES = {
    MAIN_MANUAL: "MANUAL",
    MAIN_ALTCTL: "ALTCTL",
    MAIN_POSCTL: "POSCTL",
    MAIN_AUTO: "AUTO",
    MAIN_ACRO: "ACRO",
    MAIN_OFFBOARD: "OFFBOARD",
    MAIN_STABILIZED: "STABILIZED",
}
_AUTO_SUB_NAMES = {
    SUB_AUTO_READY: "READY",
    SUB_AUTO_TAKEOFF: "TAKEOFF",
    SUB_AUTO_LOITER: "LOITER",
    SUB_AUTO_MISSION: "MISSION",
    SUB_AUTO_RTL: "RTL",
    SUB_AUTO_LAND: "LAND",
}

# Every mode an operator may ask for by name: name -> (main, sub).
MODES: dict[str, tuple[int, int]] = {
    name: (main, 0) for main, name in _MAIN_NAMES.items() if main != MAIN_AUTO
}
MODES.update({f"AUTO.{name}": (MAIN_AUTO, sub) for sub, name in _AUTO_SUB_NAMES.items()})


# What operators type besides PX4's names: MAVProxy's PX4 mode list (LOITER, MISSION, RTL, LAND,
# TAKEOFF) and QGroundControl's labels (Hold, Return, Position, Altitude); any case.
ALIASES: dict[str, str] = {
    "LOITER": "AUTO.LOITER",
    "HOLD": "AUTO.LOITER",
    "MISSION": "AUTO.MISSION",
    "RTL": "AUTO.RTL",
    "RETURN": "AUTO.RTL",
    "LAND": "AUTO.LAND",
    "TAKEOFF": "AUTO.TAKEOFF",
    "POSITION": "POSCTL",
    "ALTITUDE": "ALTCTL",
}


def custom_mode(main_mode: int, sub_mode: int = 0) -> int:
    """HEARTBEAT ``custom_mode`` of a PX4 (main, sub) mode."""
    return (main_mode & 0xFF) << 16 | (sub_mode & 0xFF) << 24


def split_custom_mode(custom: int) -> tuple[int, int]:
    """(main_mode, sub_mode) of a PX4 ``custom_mode``."""
    return (custom >> 16) & 0xFF, (custom >> 24) & 0xFF


def mode_name(custom: int) -> str:
    """QGC-style name of a PX4 ``custom_mode``; unknown values read ``UNKNOWN(main,sub)``."""
    main, sub = split_custom_mode(custom)
    if main == MAIN_AUTO:
        sub_name = _AUTO_SUB_NAMES.get(sub)
        return f"AUTO.{sub_name}" if sub_name else f"UNKNOWN({main},{sub})"
    if main == MAIN_POSCTL and sub == SUB_POSCTL_ORBIT:
        return "POSCTL.ORBIT"
    name = _MAIN_NAMES.get(main)
    return name if name else f"UNKNOWN({main},{sub})"


def parse_mode(name: str) -> tuple[int, int]:
    """(main, sub) for a mode name or alias (case-insensitive: ``loiter``, ``hold``, ``rtl``);
    ValueError lists the known names."""
    key = name.strip().upper()
    key = ALIASES.get(key, key)
    if key in MODES:
        return MODES[key]
    aliases = ", ".join(a.lower() for a in ALIASES)
    raise ValueError(f"unknown PX4 mode {name!r}; known: {', '.join(sorted(MODES))} (or {aliases})")
