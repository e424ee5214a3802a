"""The high-rate telemetry compiled: due check, field values and MAVLink 2 frames in one call.

Per tick and link, ``pack_hot`` writes the frames of the HOT messages that are due (streams.py's
rule, on the link's rows of ``IV`` / ``NX``) one after the other into that link's row of ``OUT``,
numbered from the link's sequence; the vehicle then adds the other messages due (Python, from
``telemetry.BUILDERS``) and sends the tick's frames of a link in one datagram. The values are
those of ``telemetry.py``'s builders for the same row, the frames those of ``frames.py`` (and so of
pymavlink), byte for byte: ``tests/sitl/test_vehicle_frames.py`` checks both on random rows.
Little-endian only (the payload is written through typed views of a byte buffer).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.physics import layout as P  # noqa: N812
from sitl_models.vehicle.fc import layout as L  # noqa: N812
from sitl_models.vehicle.fc.jit import jit

Arr = NDArray[np.float64]
IArr = NDArray[np.int64]
U8 = NDArray[np.uint8]

HOT: tuple[int, ...] = (
    mavlink.MAVLINK_MSG_ID_HIGHRES_IMU,
    mavlink.MAVLINK_MSG_ID_ATTITUDE,
    mavlink.MAVLINK_MSG_ID_ATTITUDE_QUATERNION,
    mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED,
    mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT,
    mavlink.MAVLINK_MSG_ID_ATTITUDE_TARGET,
    mavlink.MAVLINK_MSG_ID_VFR_HUD,
    mavlink.MAVLINK_MSG_ID_ACTUATOR_OUTPUT_STATUS,
)
NHOT = len(HOT)
_CRC_EXTRA = np.array([mavlink.mavlink_map[m].crc_extra for m in HOT], dtype=np.int64)
_MSGID = np.array(HOT, dtype=np.int64)
H_IMU, H_ATT, H_ATTQ, H_LPN, H_GPI, H_ATT_TGT, H_VFR, H_ACT = range(NHOT)
MAX_FRAME = 10 + 255 + 2
OUT_BYTES = NHOT * MAX_FRAME  # one link's buffer: every HOT message at its longest


@jit
def _crc(buf: U8, start: int, end: int, extra: int) -> int:
    """X.25 (MCRF4XX) over buf[start:end], then CRC_EXTRA."""
    crc = 0xFFFF
    for i in range(start, end + 1):
        b = extra if i == end else int(buf[i])
        tmp = (b ^ (crc & 0xFF)) & 0xFF
        tmp = (tmp ^ (tmp << 4)) & 0xFF
        crc = ((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4)) & 0xFFFF
    return crc


@jit
def _frame(out: U8, off: int, seq: int, sysid: int, compid: int, h: int, pay: U8, plen: int) -> int:
    """frames.frame: header, payload without trailing zeros (one byte at least), CRC; new offset."""
    while plen > 1 and pay[plen - 1] == 0:
        plen -= 1
    msgid = _MSGID[h]
    out[off] = 0xFD
    out[off + 1] = plen
    out[off + 2] = 0
    out[off + 3] = 0
    out[off + 4] = seq & 0xFF
    out[off + 5] = sysid
    out[off + 6] = compid
    out[off + 7] = msgid & 0xFF
    out[off + 8] = (msgid >> 8) & 0xFF
    out[off + 9] = (msgid >> 16) & 0xFF
    for i in range(plen):
        out[off + 10 + i] = pay[i]
    end = off + 10 + plen
    crc = _crc(out, off + 1, end, _CRC_EXTRA[h])
    out[end] = crc & 0xFF
    out[end + 1] = crc >> 8
    return end + 2


@jit
def _euler(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """quat.to_euler."""
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = max(-1.0, min(1.0, 2.0 * (w * y - z * x)))
    return roll, math.asin(s), math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


@jit
def _ms(t_s: float) -> int:
    return int(t_s * 1000.0) & 0xFFFFFFFF


@jit
def _clamp16(x: float) -> int:
    return max(-32768, min(32767, round(x)))


@jit
def _payload(h: int, r: Arr, k: Arr, S: Arr, pay: U8) -> int:
    """telemetry.py's builder ``h`` into ``pay`` (wire order); returns the untrimmed length."""
    f = pay.view(np.float32)
    u32 = pay.view(np.uint32)
    t = r[L.S_T]
    for i in range(pay.shape[0]):
        pay[i] = 0
    if h == H_IMU:  # Q time_usec, f xacc..zgyro xmag..zmag abs/diff pressure pressure_alt temperature, H, B
        pay.view(np.uint64)[0] = int(t * 1e6)
        for c in range(3):
            f[2 + c] = r[L.S_ACC + c]
            f[5 + c] = r[L.S_GYRO + c]
        f[13] = math.nan
        f[14] = math.nan
        pay.view(np.uint16)[30] = 0x3F
        return 63
    if h in (H_ATT, H_ATTQ, H_LPN, H_ATT_TGT):
        u32[0] = _ms(t)
    gok = r[L.X_GYRO_LP_OK] != 0.0
    if h == H_ATT:  # I time, f roll pitch yaw rollspeed pitchspeed yawspeed
        f[1], f[2], f[3] = _euler(r[L.S_Q], r[L.S_Q + 1], r[L.S_Q + 2], r[L.S_Q + 3])
        for c in range(3):
            f[4 + c] = r[L.X_GYRO_LP + c] if gok else 0.0
        return 28
    if h == H_ATTQ:  # I time, f q1..q4 rollspeed pitchspeed yawspeed repr_offset_q[4]
        for c in range(4):
            f[1 + c] = r[L.S_Q + c]
        for c in range(3):
            f[5 + c] = r[L.X_GYRO_LP + c] if gok else 0.0
        return 48
    if h == H_LPN:  # I time, f x y z vx vy vz
        for c in range(3):
            f[1 + c] = r[L.S_P + c]
            f[4 + c] = r[L.S_V + c]
        return 28
    if h == H_GPI:  # I time, i lat lon alt relative_alt, h vx vy vz, H hdg
        i32 = pay.view(np.int32)
        i16 = pay.view(np.int16)
        u32[0] = _ms(t)
        n, e, d = r[L.S_P], r[L.S_P + 1], r[L.S_P + 2]
        lat = k[L.K_LAT0] + math.degrees(n / k[L.K_RADIUS])
        lon = k[L.K_LON0] + math.degrees(e / (k[L.K_RADIUS] * math.cos(math.radians(k[L.K_LAT0]))))
        lon = (lon + 180.0) % 360.0 - 180.0
        i32[1] = round(lat * 1e7)
        i32[2] = round(lon * 1e7)
        i32[3] = round((k[L.K_ALT0] - d) * 1000.0)
        i32[4] = round((r[L.C_HOME + 2] - d) * 1000.0)
        for c in range(3):
            i16[10 + c] = _clamp16(r[L.S_V + c] * 100.0)
        yaw = _euler(r[L.S_Q], r[L.S_Q + 1], r[L.S_Q + 2], r[L.S_Q + 3])[2]
        pay.view(np.uint16)[13] = round(math.degrees(yaw) % 360.0 * 100.0) % 36000
        return 28
    frac = r[L.O_THRUST_SP] / k[L.K_MAX_THRUST]
    if h == H_ATT_TGT:  # I time, f q[4] body rates (3) thrust, B type_mask
        q = L.O_Q_SP if r[L.O_Q_SP_OK] != 0.0 else L.S_Q
        for c in range(4):
            f[1 + c] = r[q + c]
        for c in range(3):
            f[5 + c] = r[L.O_RATE_SP + c]
        f[8] = frac
        return 37
    if h == H_VFR:  # f airspeed groundspeed alt climb, h heading, H throttle
        vx, vy = r[L.S_V], r[L.S_V + 1]
        gs = math.hypot(vx, vy)
        f[0] = gs
        f[1] = gs
        f[2] = k[L.K_ALT0] - r[L.S_P + 2]
        f[3] = -r[L.S_V + 2]
        yaw = _euler(r[L.S_Q], r[L.S_Q + 1], r[L.S_Q + 2], r[L.S_Q + 3])[2]
        pay.view(np.int16)[8] = round(math.degrees(yaw) % 360.0) % 360
        pay.view(np.uint16)[9] = round(100.0 * frac)
        return 20
    # H_ACT: Q time_usec, I active, f actuator[32]: the rotors' actual speeds, bits 0-3
    pay.view(np.uint64)[0] = int(t * 1e6)
    u32[2] = 0xF
    i = int(k[L.K_INDEX])
    for c in range(4):
        f[3 + c] = S[i, P.N0 + c]
    return 140


@jit
def pack_hot(
    V: Arr, K: Arr, S: Arr, LJ: IArr, IV: Arr, NX: Arr, SEQ: IArr, t_s: float, OUT: U8, NB: IArr, NF: IArr
) -> None:
    """For each link l (of vehicle row LJ[l]): the due HOT frames into OUT[l, :NB[l]], NF[l] of them,
    SEQ[l] advanced by as many; IV[l, h] is the interval of HOT[h] (NaN: off), NX[l, h] its next due
    time (NaN: never sent), advanced as ``StreamTable.due`` does."""
    pay = np.empty(160, dtype=np.uint8)
    eps = 1e-9
    for lk in range(LJ.shape[0]):
        j = LJ[lk]
        r = V[j]
        k = K[j]
        off = 0
        nf = 0
        seq = SEQ[lk]
        sysid, compid = int(k[L.K_SYSID]), int(k[L.K_COMPID])
        for h in range(NHOT):
            iv = IV[lk, h]
            if math.isnan(iv):
                continue
            nxt = NX[lk, h]
            if not math.isnan(nxt) and t_s + eps < nxt:
                continue
            nxt = t_s + iv if math.isnan(nxt) else nxt + iv
            if nxt <= t_s:
                nxt = t_s + iv
            NX[lk, h] = nxt
            plen = _payload(h, r, k, S, pay)
            off = _frame(OUT[lk], off, seq, sysid, compid, h, pay, plen)
            seq = (seq + 1) & 0xFF
            nf += 1
        NB[lk] = off
        NF[lk] = nf
        SEQ[lk] = seq


class Telemetry:
    """The arrays ``pack_hot`` works on for ``n`` links (a vehicle's, or a fleet's, row by link)."""

    def __init__(self, n: int) -> None:
        self.IV = np.full((n, NHOT), math.nan)
        self.NX = np.full((n, NHOT), math.nan)
        self.SEQ = np.zeros(n, dtype=np.int64)
        self.OUT = np.zeros((n, OUT_BYTES), dtype=np.uint8)
        self.NB = np.zeros(n, dtype=np.int64)
        self.NF = np.zeros(n, dtype=np.int64)

    def rows(self, start: int, stop: int) -> Telemetry:
        """Links ``start:stop`` of these arrays (views)."""
        t = Telemetry.__new__(Telemetry)
        t.IV, t.NX, t.SEQ = self.IV[start:stop], self.NX[start:stop], self.SEQ[start:stop]
        t.OUT, t.NB, t.NF = self.OUT[start:stop], self.NB[start:stop], self.NF[start:stop]
        return t

    def attach(self, links: Sequence[Any]) -> None:
        """The links' sequence numbers live in ``SEQ`` (``UdpMavLink.attach_seq``)."""
        for i, lk in enumerate(links):
            lk.attach_seq(self.SEQ[i : i + 1])

    def queue(self, links: Sequence[Any]) -> None:
        """Queue each link's packed frames (``UdpMavLink.queue``; they leave with its ``flush``)."""
        counts = self.NF.tolist()
        if not any(counts):
            return
        sizes = self.NB.tolist()
        for i, lk in enumerate(links):
            if counts[i]:
                lk.queue(self.OUT[i, : sizes[i]].tobytes(), counts[i])

    def pack(self, links: Sequence[Any], V: Arr, K: Arr, S: Arr, LJ: IArr, t_s: float) -> None:
        """``pack_hot`` for these (attached) links. A link with nowhere to send counts its frames as
        not sent and keeps its sequence number."""
        pack_hot(V, K, S, LJ, self.IV, self.NX, self.SEQ, t_s, self.OUT, self.NB, self.NF)
        for i, lk in enumerate(links):
            if lk.remote is None:
                n = int(self.NF[i])
                lk.counters["tx_no_remote"] += n
                lk.seq -= n
                self.NF[i] = 0
