"""The vehicle's struct-packed frames equal pymavlink's byte for byte (for every message it streams
or answers with, on random field values) and use the link's sequence number; the compiled
high-rate telemetry equals the Python builders' frames for random flight-core rows."""

from __future__ import annotations

import struct
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import new_codec
from sitl_models.physics import layout as P  # noqa: N812
from sitl_models.vehicle.fc import layout as L  # noqa: N812
from sitl_models.vehicle.fc.rows import new_rows
from sitl_models.vehicle.geodesy import GeoOrigin
from sitl_models.vehicle.mavlink.frames import packer
from sitl_models.vehicle.mavlink.jit_telemetry import H_LPN, HOT, NHOT, Telemetry, pack_hot
from sitl_models.vehicle.mavlink.streams import StreamTable
from sitl_models.vehicle.mavlink.telemetry import BUILDERS, Snapshot

IDS = sorted(
    {
        *BUILDERS,
        mavlink.MAVLINK_MSG_ID_TIMESYNC,
        mavlink.MAVLINK_MSG_ID_STATUSTEXT,
        mavlink.MAVLINK_MSG_ID_COMMAND_ACK,
        mavlink.MAVLINK_MSG_ID_PARAM_VALUE,
    }
)
_INTS = {
    "uint8_t": (0, 2**8 - 1), "int8_t": (-(2**7), 2**7 - 1), "uint16_t": (0, 2**16 - 1),
    "int16_t": (-(2**15), 2**15 - 1), "uint32_t": (0, 2**32 - 1), "int32_t": (-(2**31), 2**31 - 1),
    "uint64_t": (0, 2**64 - 1), "int64_t": (-(2**63), 2**63 - 1),
}  # fmt: skip


def _f32(x: float) -> float:
    return float(struct.unpack("<f", struct.pack("<f", x))[0])


def _field(ftype: str, n: int) -> st.SearchStrategy[Any]:
    if ftype == "char":
        return st.binary(max_size=n)
    if ftype in ("float", "double"):
        one = st.one_of(st.just(0.0), st.floats(allow_infinity=True, allow_nan=True, width=32))
        if ftype == "float":
            one = one.map(_f32)
    else:
        lo, hi = _INTS[ftype]
        one = st.one_of(st.just(0), st.integers(lo, hi))
    return st.lists(one, min_size=n, max_size=n) if n else one


def _values(cls: Any) -> st.SearchStrategy[tuple[Any, ...]]:
    types = dict(zip(cls.fieldnames, cls.fieldtypes, strict=True))  # constructor order
    lengths = dict(zip(cls.ordered_fieldnames, cls.array_lengths, strict=True))  # wire order
    return st.tuples(*(_field(types[name], lengths[name]) for name in cls.fieldnames))


@pytest.mark.parametrize("msgid", IDS, ids=[mavlink.mavlink_map[i].msgname for i in IDS])
def test_frame_equals_pymavlink(msgid: int) -> None:
    cls = mavlink.mavlink_map[msgid]
    ref = new_codec(7, 1)
    p = packer(msgid)

    @settings(max_examples=60, deadline=None)
    @given(_values(cls), st.integers(0, 255))
    def check(values: tuple[Any, ...], seq: int) -> None:
        ref.seq = seq
        ours = p.pack(values, seq, 7, 1)
        theirs = bytes(cls(*values).pack(ref))
        assert ours == theirs

    check()


def test_all_zero_payload_keeps_one_byte() -> None:
    mav, ref = new_codec(7, 1), new_codec(7, 1)
    ours = packer(mavlink.MAVLINK_MSG_ID_TIMESYNC).pack((0, 0), mav.seq, 7, 1)
    assert ours == bytes(mavlink.MAVLink_timesync_message(0, 0).pack(ref))
    assert ours[1] == 1  # payload length


# ---- the compiled high-rate telemetry ----------------------------------------------------------------
class _Src:
    """The vehicle as a ``Snapshot`` sees it, for the hot messages."""

    def __init__(self, geo: GeoOrigin, S: np.ndarray, r: np.ndarray) -> None:
        self.sysid, self.geo, self.cells, self._S = 7, geo, 3, S
        self.home_ned_m = (float(r[L.C_HOME]), float(r[L.C_HOME + 1]), float(r[L.C_HOME + 2]))

    def max_thrust(self) -> float:
        return 32.0

    def cobot_state(self) -> Any:
        n = self._S[0, P.N0 : P.N0 + 4]
        return SimpleNamespace(rotor_speed_rad_s=(float(n[0]), float(n[1]), float(n[2]), float(n[3])))


coord = st.floats(-2e4, 2e4)
unit = st.floats(-1.0, 1.0)


@st.composite
def rows(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, np.ndarray, GeoOrigin]:
    V, K = new_rows(1)
    r, k = V[0], K[0]
    r[L.S_T] = draw(st.floats(0.0, 5e5))
    for c in range(3):
        r[L.S_P + c], r[L.S_V + c] = draw(coord), draw(st.floats(-400.0, 400.0))
        r[L.S_GYRO + c], r[L.S_ACC + c] = draw(st.floats(-30.0, 30.0)), draw(st.floats(-50.0, 50.0))
        r[L.X_GYRO_LP + c], r[L.O_RATE_SP + c] = draw(st.floats(-30.0, 30.0)), draw(st.floats(-30.0, 30.0))
        r[L.C_HOME + c] = draw(coord)
    q = np.array([draw(unit) for _ in range(4)])
    q = q / np.linalg.norm(q) if np.linalg.norm(q) > 1e-3 else np.array([1.0, 0.0, 0.0, 0.0])
    r[L.S_Q : L.S_Q + 4] = q
    r[L.O_Q_SP : L.O_Q_SP + 4] = np.roll(q, 1)
    r[L.X_GYRO_LP_OK], r[L.O_Q_SP_OK] = float(draw(st.booleans())), float(draw(st.booleans()))
    r[L.O_THRUST_SP] = draw(st.floats(0.0, 32.0))
    lat, lon = draw(st.floats(-80.0, 80.0)), draw(st.floats(-180.0, 180.0))
    geo = GeoOrigin(
        lat, lon, draw(st.floats(-500.0, 500.0)), draw(st.sampled_from([2_574_730.0, 6_371_000.0]))
    )
    k[L.K_LAT0], k[L.K_LON0], k[L.K_ALT0], k[L.K_RADIUS] = geo.lat_deg, geo.lon_deg, geo.alt_m, geo.radius_m
    k[L.K_MAX_THRUST], k[L.K_SYSID], k[L.K_COMPID], k[L.K_INDEX] = 32.0, 7, 1, 0
    S = np.zeros((2, P.NCOL))
    S[0, P.N0 : P.N0 + 4] = [draw(st.floats(0.0, 2000.0)) for _ in range(4)]
    return V, K, S, geo


@pytest.mark.parametrize("h", range(NHOT), ids=[mavlink.mavlink_map[m].msgname for m in HOT])
def test_compiled_hot_frames_equal_the_builders_frames(h: int) -> None:
    @settings(max_examples=150, deadline=None)
    @given(rows(), st.integers(0, 255))
    def check(case: tuple[np.ndarray, np.ndarray, np.ndarray, GeoOrigin], seq: int) -> None:
        V, K, S, geo = case
        tel = Telemetry(1)
        tel.IV[0, h] = 0.01
        tel.SEQ[0] = seq
        pack_hot(V, K, S, np.zeros(1, dtype=np.int64), tel.IV, tel.NX, tel.SEQ, float(V[0, L.S_T]),
                 tel.OUT, tel.NB, tel.NF)  # fmt: skip
        ref = new_codec(7, 1)
        ref.seq = seq
        values = BUILDERS[HOT[h]](Snapshot(_Src(geo, S, V[0]), V[0].tolist()))  # type: ignore[arg-type]
        assert tel.NF[0] == 1
        assert tel.SEQ[0] == (seq + 1) % 256
        assert tel.OUT[0, : tel.NB[0]].tobytes() == packer(HOT[h]).pack(values, seq, 7, 1)

    check()


def test_hot_streams_follow_the_stream_rule() -> None:
    """pack_hot's due times are StreamTable.due's: 30 Hz on a 250 Hz tick, over 10 s."""
    tab = StreamTable({HOT[H_LPN]: 30.0}, BUILDERS, 0.004, HOT)
    twin = StreamTable({HOT[H_LPN]: 30.0}, BUILDERS, 0.004, HOT)
    V, K = new_rows(1)
    S = np.zeros((1, P.NCOL))
    tel = Telemetry(1)
    twin.attach(tel.IV[0], tel.NX[0])
    sent = 0
    for tick in range(2500):
        t = tick * 0.004
        pack_hot(V, K, S, np.zeros(1, dtype=np.int64), tel.IV, tel.NX, tel.SEQ, t, tel.OUT, tel.NB, tel.NF)
        assert (tel.NF[0] == 1) == (HOT[H_LPN] in tab.due(t))
        sent += int(tel.NF[0])
    assert sent == 300
