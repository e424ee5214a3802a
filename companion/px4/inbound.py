"""The hot messages from PX4 decoded straight from their checked frames, without pymavlink's codec.

The splitter (:mod:`companion.bridge.framing`) has already checked a frame's start byte, length and
CRC (with the message's CRC_EXTRA, as pymavlink's ``MAVLink.decode`` does); what is left of a
decode is the payload. For the messages the companion reads at the IMU rate (HIGHRES_IMU and
TIMESYNC: 250 Hz per Cobot) and the telemetry its views keep (ATTITUDE, LOCAL_POSITION_NED,
GLOBAL_POSITION_INT) :func:`decode_hot` gives the dialect's lean message
(:mod:`mavlink_dialect.lean_decode`: the fields pymavlink's message holds, in a tuple; ~3 us
instead of pymavlink's ~20-45 us on this machine). Every other message, and MAVLink 1 frames,
are left to pymavlink (``None``).
"""

from __future__ import annotations

from companion.bridge.framing import STX_V2, Frame
from mavlink_dialect.generated import shapeshifter as d
from mavlink_dialect.lean_decode import LeanMessage, lean

HOT_MSGIDS = frozenset(
    {
        d.MAVLINK_MSG_ID_HIGHRES_IMU,
        d.MAVLINK_MSG_ID_TIMESYNC,
        d.MAVLINK_MSG_ID_ATTITUDE,
        d.MAVLINK_MSG_ID_LOCAL_POSITION_NED,
        d.MAVLINK_MSG_ID_GLOBAL_POSITION_INT,
    }
)


def decode_hot(frame: Frame) -> LeanMessage | None:
    """``frame`` (checked) decoded if it is a MAVLink 2 frame of :data:`HOT_MSGIDS`, else None."""
    if frame.msgid not in HOT_MSGIDS or frame.raw[0] != STX_V2:
        return None
    return lean(frame.raw)
