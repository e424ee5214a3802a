"""Thin loader for the generated dialect: ids, the dialect name, and pymavlink connections.

pymavlink's ``mavutil`` looks dialects up as ``pymavlink.dialects.v20.<name>``; we register our
generated module under that name (no copy into site-packages) so that
``mavutil.mavlink_connection(..., dialect="shapeshifter")`` decodes our messages.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

from .generated import shapeshifter as mavlink

DIALECT = "shapeshifter"
XML_PATH = Path(__file__).resolve().parent / "shapeshifter.xml"

MSG_DOCK_STATUS = mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS
MSG_CONFIGURATION = mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION
MSG_ROLL_SETPOINT = mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT
MSG_MOTOR_COMMAND = mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND
MSG_ENERGY_STATUS = mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS
MSG_GROUND_ESTIMATE = mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE
CMD_PEM = mavlink.MAV_CMD_SHAPESHIFTER_PEM
CMD_SET_CONFIGURATION = mavlink.MAV_CMD_SHAPESHIFTER_SET_CONFIGURATION
CMD_DOCK_PREPARE = mavlink.MAV_CMD_SHAPESHIFTER_DOCK_PREPARE
CMD_ROLL_DISTANCE = mavlink.MAV_CMD_SHAPESHIFTER_ROLL_DISTANCE

DIALECT_MESSAGE_IDS: tuple[int, ...] = (
    MSG_DOCK_STATUS,
    MSG_CONFIGURATION,
    MSG_ROLL_SETPOINT,
    MSG_MOTOR_COMMAND,
    MSG_ENERGY_STATUS,
    MSG_GROUND_ESTIMATE,
)
DIALECT_COMMAND_IDS: tuple[int, ...] = (
    CMD_PEM,
    CMD_SET_CONFIGURATION,
    CMD_DOCK_PREPARE,
    CMD_ROLL_DISTANCE,
)


def dialect_xml_text() -> str:
    """The dialect XML to hand to MAVSDK's ``MavlinkDirect.load_custom_xml``.

    The file as shipped: MAVSDK 4.1 (libmav) ignores ``<include>`` (common.xml is built in) and
    reads the ``<messages>``; an XML it cannot parse raises ``MavlinkDirectError``
    (tests/dialect/test_dialect_mavsdk.py).
    """
    return XML_PATH.read_text(encoding="utf-8")


def install_into_pymavlink() -> ModuleType:
    """Register the generated module as pymavlink dialect ``shapeshifter`` (MAVLink 2)."""
    os.environ["MAVLINK20"] = "1"
    from pymavlink import mavutil
    from pymavlink.dialects import v20

    sys.modules[f"pymavlink.dialects.v20.{DIALECT}"] = mavlink
    v20.shapeshifter = mavlink  # type: ignore[attr-defined]
    mavutil.set_dialect(DIALECT)
    return mavlink  # type: ignore[no-any-return]


def mavlink_connection(device: str, **kwargs: Any) -> Any:
    """``mavutil.mavlink_connection`` with this dialect (e.g. ``udpin:127.0.0.1:14550``)."""
    install_into_pymavlink()
    from pymavlink import mavutil

    return mavutil.mavlink_connection(device, dialect=DIALECT, **kwargs)


def new_codec(srcSystem: int = 0, srcComponent: int = 0) -> Any:
    """A bare MAVLink 2 encoder/decoder (no I/O), ``mavlink.MAVLink``."""
    mav = mavlink.MAVLink(None, srcSystem=srcSystem, srcComponent=srcComponent)
    mav.robust_parsing = True
    return mav
