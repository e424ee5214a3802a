"""A corrupted vehicle time does not stop (or crash) the lockstep companion: found by fuzzing.

With ``--lockstep`` the companion's clock is the newest HIGHRES_IMU time of either Cobot. A
CRC-valid HIGHRES_IMU with time_usec 2^64 - 1 made it 1.8e13 s for good: every timeout (the
safety stop's too) stopped, and the next TIMESYNC answer (tc1 = the clock in ns) could not be
packed, which raised out of ``Companion.poll`` (struct.error): the companion process died.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from scripted_pair import ScriptedPair


@pytest.fixture
def pair() -> Iterator[ScriptedPair]:
    p = ScriptedPair()
    yield p
    p.close()


def test_a_corrupted_imu_time_does_not_stop_the_lockstep_clock(pair: ScriptedPair) -> None:
    """The bad time is not taken: the clock (in the TIMESYNC answers) goes on with the real IMU."""
    pair.start()
    pair.top.ep.send("highres_imu", 2**64 - 1, 0.0, 0.0, -1.35, 0.0, 0.0, 0.0, 0, 0, 0, 0, 0, 0, 0, 0)
    pair.step(5)
    pair.top.ep.send("timesync", 0, 42)
    pair.step(1)
    answer = [m for m in pair.top.received if m.get_type() == "TIMESYNC" and m.ts1 == 42]
    assert answer
    assert answer[-1].tc1 == pytest.approx(pair.t_us * 1000, abs=50e6)  # within 50 ms of the IMU's
