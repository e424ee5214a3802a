"""The frames the companion itself sends, packed with the dialect's pymavlink codec (MAVLink 2).

One :class:`Encoder` per companion: its sysid/compid (default 191/191, MAV_COMP_ID_ONBOARD_COMPUTER)
and one sequence counter, as a MAVLink component has. Methods return the packed frame; sending
is the caller's business.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import fastcrc

from mavlink_dialect.generated import shapeshifter as d
from mavlink_dialect.loader import new_codec

from .offboard import OffboardSetpoint, position_target_args

STATUSTEXT_MAX = 50
_crc16 = fastcrc.crc16.mcrf4xx


class _HandPacked:
    """What packing one message by hand needs: its wire-order struct, id bytes and CRC_EXTRA."""

    __slots__ = ("crc_extra", "msgid", "pack")

    def __init__(self, cls: Any) -> None:
        self.pack = cls.unpacker.pack  # the dialect's own wire-order format
        self.msgid: bytes = int(cls.id).to_bytes(3, "little")
        self.crc_extra: bytes = bytes((cls.crc_extra,))


_MOTOR = _HandPacked(d.MAVLink_shapeshifter_motor_command_message)
_TIMESYNC = _HandPacked(d.MAVLink_timesync_message)


class Encoder:
    def __init__(self, sysid: int, compid: int) -> None:
        self.sysid = sysid
        self.compid = compid
        self.mav = new_codec(sysid, compid)
        self._text_id = 0

    def _pack(self, msg: Any) -> bytes:
        """Pack with the component's sequence number, then advance it (as ``MAVLink.send``)."""
        raw = bytes(msg.pack(self.mav))
        self.mav.seq = (self.mav.seq + 1) % 256
        return raw

    def heartbeat(self, system_status: int = d.MAV_STATE_ACTIVE) -> bytes:
        msg = self.mav.heartbeat_encode(
            d.MAV_TYPE_ONBOARD_CONTROLLER, d.MAV_AUTOPILOT_INVALID, 0, 0, system_status
        )
        return self._pack(msg)

    def configuration(
        self,
        time_usec: int,
        configuration: int,
        imu_sysid: int,
        base_sysid: int,
        top_sysid: int,
        link_ok_bits: int,
        safety_stop: bool,
        rolled_distance_m: float,
        cobot_sysids: Sequence[int] = (0, 0),
        frames_withheld: Sequence[int] = (0, 0),
        max_roll_rate_rad_s: float = 0.0,
    ) -> bytes:
        """``cobot_sysids``/``frames_withheld``: per Cobot link (two), and the roll rate limit
        (0: not reported), the MAVLink 2 extensions."""
        msg = self.mav.shapeshifter_configuration_encode(
            time_usec,
            configuration,
            imu_sysid,
            base_sysid,
            top_sysid,
            link_ok_bits,
            1 if safety_stop else 0,
            rolled_distance_m,
            list(cobot_sysids)[:2] + [0] * (2 - len(cobot_sysids)),
            list(frames_withheld)[:2] + [0] * (2 - len(frames_withheld)),
            max_roll_rate_rad_s,
        )
        return self._pack(msg)

    def ground_estimate(
        self,
        time_usec: int,
        north_m: float,
        east_m: float,
        crr: float,
        crr_sigma: float,
        slope_rad: float,
        distance_m: float,
        samples: int,
    ) -> bytes:
        """SHAPESHIFTER_GROUND_ESTIMATE: C_rr learnt over the last metres of steady rolling."""
        msg = self.mav.shapeshifter_ground_estimate_encode(
            time_usec, north_m, east_m, crr, crr_sigma, slope_rad, distance_m, min(max(samples, 0), 0xFFFF)
        )
        return self._pack(msg)

    def statustext(self, text: str, severity: int) -> list[bytes]:
        """STATUSTEXT frames; a text longer than 50 bytes goes in chunks (MAVLink 2 id/chunk_seq)."""
        raw = text.encode("utf-8", errors="replace")
        if len(raw) <= STATUSTEXT_MAX:
            return [self._pack(self.mav.statustext_encode(severity, raw))]
        self._text_id = self._text_id % 0xFFFF + 1
        chunks = [raw[i : i + STATUSTEXT_MAX] for i in range(0, len(raw), STATUSTEXT_MAX)]
        if len(chunks[-1]) == STATUSTEXT_MAX:
            chunks.append(b"")  # a short (NUL-terminated) last chunk ends the text
        return [
            self._pack(self.mav.statustext_encode(severity, c, self._text_id, k))
            for k, c in enumerate(chunks)
        ]

    def command_ack(self, command: int, result: int, target_system: int, target_component: int) -> bytes:
        msg = self.mav.command_ack_encode(command, result, 0, 0, target_system, target_component)
        return self._pack(msg)

    def mission_ack(self, target_system: int, target_component: int, result: int, mission_type: int) -> bytes:
        msg = self.mav.mission_ack_encode(target_system, target_component, result, mission_type)
        return self._pack(msg)

    def command_long(
        self,
        target_system: int,
        target_component: int,
        command: int,
        confirmation: int,
        params: Sequence[float],
    ) -> bytes:
        msg = self.mav.command_long_encode(target_system, target_component, command, confirmation, *params)
        return self._pack(msg)

    def position_target(
        self, sp: OffboardSetpoint, time_boot_ms: int, target_system: int, target_component: int
    ) -> bytes:
        args = position_target_args(sp, time_boot_ms, target_system, target_component)
        msg = self.mav.set_position_target_local_ned_encode(*args)
        return self._pack(msg)

    def motor_command(
        self,
        target_system: int,
        target_component: int,
        time_usec: int,
        seq: int,
        rotor_speed_rad_s: Sequence[float],
        zero_torque: bool,
    ) -> bytes:
        """SHAPESHIFTER_MOTOR_COMMAND packed by hand (the rolling loop's hot path), byte for byte
        what pymavlink packs: wire order time_usec, seq, rotor_speed[4], targets, flags; trailing
        zero bytes trimmed (MAVLink 2); CRC with CRC_EXTRA."""
        flags = d.SHAPESHIFTER_MOTOR_FLAG_ZERO_TORQUE if zero_torque else 0
        n = rotor_speed_rad_s
        payload = _MOTOR.pack(
            time_usec, seq & 0xFFFFFFFF, n[0], n[1], n[2], n[3], target_system, target_component, flags
        )
        return self._frame(_MOTOR, payload)

    def _frame(self, kind: _HandPacked, payload: bytes) -> bytes:
        """A MAVLink 2 frame around a packed payload, byte for byte as pymavlink's ``_pack``:
        trailing zero bytes trimmed (at least one kept), the component's seq (then advanced),
        the CRC over header and payload with CRC_EXTRA."""
        plen = len(payload)
        while plen > 1 and payload[plen - 1] == 0:
            plen -= 1
        mav = self.mav
        head = bytes((0xFD, plen, 0, 0, mav.seq, mav.srcSystem, mav.srcComponent))
        body = head + kind.msgid + payload[:plen]
        crc = _crc16(body[1:] + kind.crc_extra)
        mav.seq = (mav.seq + 1) % 256
        return body + bytes((crc & 0xFF, crc >> 8))

    def actuator_control_target(
        self, target_system: int, target_component: int, time_usec: int, controls: Sequence[float]
    ) -> bytes:
        """Legacy (PX4 <= 1.13) direct actuator message: 8 controls, group 0."""
        c = [*controls, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0][:8]
        msg = self.mav.set_actuator_control_target_encode(time_usec, 0, target_system, target_component, c)
        return self._pack(msg)

    def timesync(self, tc1: int, ts1: int) -> bytes:
        """TIMESYNC (tc1, ts1) packed by hand: the lockstep's answer, every tick."""
        return self._frame(_TIMESYNC, _TIMESYNC.pack(tc1, ts1))
