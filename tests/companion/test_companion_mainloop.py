"""The main loop's order and bounds, over real UDP: Cobot links first, the GCS link capped per pass."""

from __future__ import annotations

import os
import socket
from collections.abc import Iterator

import pytest
from docked_wheel import docked
from test_companion_app import Rig, _gcs_command, state

from companion.pair.state import PairConfig
from companion.settings import CompanionSettings


@pytest.fixture
def rig() -> Iterator[Rig]:
    yield from docked(CompanionSettings(gcs_datagrams_per_pass=16))


def _flood(rig: Rig, n: int) -> None:
    """``n`` datagrams of junk (random bytes with MAVLink start bytes) into the companion's GCS port."""
    junk = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        for k in range(n):
            junk.sendto(b"\xfd" + os.urandom(40 + k % 200), rig.gcs_link.local_address)
    finally:
        junk.close()


def test_a_gcs_flood_waits_behind_the_cobots_and_its_excess_is_dropped(rig: Rig) -> None:
    gcs = rig.companion.gcs
    rig.gcs.send("shapeshifter_roll_setpoint", 191, 191, 0, 0.0, 1.0, 0.0)
    rig.pump()
    assert state(rig) == PairConfig.ROLLING
    _flood(rig, 3000)
    rig.t_us += 4000
    rig.imu(0)
    before = gcs.stats.rx_packets
    rig.companion.poll(0.1)
    # One pass: the IMU's motor commands went out, at most the cap of the flood was read.
    got = [m for m in rig.v[0].drain() if m.get_type() == "SHAPESHIFTER_MOTOR_COMMAND"]
    assert got
    assert got[-1].time_usec == rig.t_us
    assert gcs.stats.rx_packets - before <= 16
    assert gcs.stats.rx_dropped == 0  # one capped pass may be a burst
    for _ in range(3):
        rig.t_us += 4000
        rig.imu(0)
        rig.companion.poll(0.1)
    # A flood: capped twice in a row, the rest is dropped unparsed and counted.
    assert gcs.stats.rx_dropped > 2000
    assert gcs.stats.rx_packets + gcs.stats.rx_dropped == before + 3000
    assert rig.companion.stats()["links"]["gcs"]["rx_dropped"] == gcs.stats.rx_dropped  # type: ignore[index]
    assert state(rig) == PairConfig.ROLLING


def test_a_burst_of_commands_above_the_cap_is_handled_not_dropped(rig: Rig) -> None:
    for _ in range(24):  # e.g. a GCS that reconnects and asks everything at once
        _gcs_command(rig, 511, 0)  # MAV_CMD_SET_MESSAGE_INTERVAL to the companion: UNSUPPORTED
    rig.pump(3)
    acks = [m for m in rig.gcs.drain() if m.get_type() == "COMMAND_ACK"]
    assert len(acks) == 24
    assert rig.companion.gcs.stats.rx_dropped == 0
