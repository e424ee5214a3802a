"""Readable names for MAVLink enum values (from the generated dialect, never retyped)."""

from __future__ import annotations

from mavlink_dialect.generated import shapeshifter as mavlink


def _name(enum: str, value: int, prefix: str) -> str:
    entry = mavlink.enums.get(enum, {}).get(int(value))
    if entry is None:
        return f"{enum}({value})"
    name: str = entry.name
    return name[len(prefix) :] if name.startswith(prefix) else name


def command_name(cmd: int) -> str:
    """``MAV_CMD_NAV_TAKEOFF`` -> ``NAV_TAKEOFF``."""
    return _name("MAV_CMD", cmd, "MAV_CMD_")


def result_name(result: int) -> str:
    """``MAV_RESULT_DENIED`` -> ``DENIED``."""
    return _name("MAV_RESULT", result, "MAV_RESULT_")


def config_name(config: int) -> str:
    """``SHAPESHIFTER_CONFIG_ROLLING`` -> ``ROLLING``."""
    return _name("SHAPESHIFTER_CONFIG", config, "SHAPESHIFTER_CONFIG_")


def landed_name(state: int) -> str:
    return _name("MAV_LANDED_STATE", state, "MAV_LANDED_STATE_")


CONFIG_BY_NAME: dict[str, int] = {
    e.name[len("SHAPESHIFTER_CONFIG_") :]: int(v)
    for v, e in mavlink.enums["SHAPESHIFTER_CONFIG"].items()
    if e.name.startswith("SHAPESHIFTER_CONFIG_") and not e.name.endswith("_ENUM_END")
}
