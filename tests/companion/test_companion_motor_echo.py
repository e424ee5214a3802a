"""The companion's copy of its own motor commands to the GCS (``--motor-echo-hz``), real UDP.

The GCS link receives, per Cobot, a SHAPESHIFTER_MOTOR_COMMAND at the stated rate (companion
clock: vehicle time here) that is byte for byte one the Cobot got; 0 turns the copies off; with
the legacy motor message the copy is the dialect message in rad/s.
"""

from __future__ import annotations

from typing import Any

import pytest
from test_companion_app import CFG, Rig, _docked_rig, state

from companion.mainloop import VehicleClock
from companion.pair.state import PairConfig
from companion.settings import CompanionSettings


def _roll(rig: Rig, seconds: float) -> int:
    """Docked, then rolling on a setpoint stream (10 Hz) with both Cobots streaming IMU at 250 Hz;
    returns the echo counter before the roll (the inboxes hold only what came since)."""
    _docked_rig(rig)
    for p in (*rig.v, rig.gcs):
        p.drain()
        p.inbox.clear()
    before = rig.companion.pair.motors.echoes
    for step in range(int(seconds / 0.004)):
        rig.t_us += 4000
        if step % 25 == 0:
            rig.status(0)
            rig.status(1)
            rig.gcs.send("shapeshifter_roll_setpoint", 191, 191, 0, 0.0, 1.0, 0.0)
        rig.imu(0)
        rig.imu(1)
        rig.pump(1)
        for p in (*rig.v, rig.gcs):
            p.drain()
    assert state(rig) == PairConfig.ROLLING
    return before


def _echoes(rig: Rig, target: int) -> list[Any]:
    return [
        m
        for m in rig.gcs.of_type("SHAPESHIFTER_MOTOR_COMMAND")
        if m.get_srcSystem() == 191 and m.target_system == target
    ]


@pytest.mark.parametrize("hz", [25.0, 10.0])
def test_gcs_gets_each_cobots_motor_commands_at_the_stated_rate(hz: float) -> None:
    rig = Rig(VehicleClock(), CompanionSettings(motor_echo_hz=hz))
    try:
        before = _roll(rig, 2.0)
        for index, sysid in ((0, 1), (1, 2)):
            echoes = _echoes(rig, sysid)
            span_s = (echoes[-1].time_usec - echoes[0].time_usec) * 1e-6
            rate_hz = (len(echoes) - 1) / span_s
            assert rate_hz == pytest.approx(hz, rel=0.03), (len(echoes), span_s)
            assert len(echoes) == pytest.approx(2.0 * hz, abs=1)
            got = {bytes(m.get_msgbuf()) for m in rig.v[index].of_type("SHAPESHIFTER_MOTOR_COMMAND")}
            assert len(got) > 400  # every IMU sample gave the Cobot a command
            for m in echoes:
                assert bytes(m.get_msgbuf()) in got  # the very frame the Cobot got (seq, speeds, time)
            assert max(max(m.rotor_speed) for m in echoes) > 0.0  # a real roll, not zeros
        assert rig.companion.pair.motors.echoes - before == len(_echoes(rig, 1)) + len(_echoes(rig, 2))
    finally:
        rig.close()


def test_zero_turns_the_copies_off() -> None:
    rig = Rig(VehicleClock(), CompanionSettings(motor_echo_hz=0.0))
    try:
        _roll(rig, 0.5)
        assert rig.v[0].of_type("SHAPESHIFTER_MOTOR_COMMAND")
        assert not _echoes(rig, 1)
        assert not _echoes(rig, 2)
    finally:
        rig.close()


def test_legacy_motor_message_is_echoed_in_rad_s() -> None:
    rig = Rig(VehicleClock(), CompanionSettings(motor_message="legacy"))
    try:
        _roll(rig, 0.5)
        n_max = CFG.cobot.max_rotor_speed_rad_s(CFG.world)
        sent = {
            m.time_usec: [c * n_max for c in m.controls[:4]]
            for m in rig.v[0].of_type("SET_ACTUATOR_CONTROL_TARGET")
        }
        echoes = _echoes(rig, 1)
        assert len(echoes) == pytest.approx(0.5 * 25.0, abs=1)
        for m in echoes:
            assert list(m.rotor_speed) == pytest.approx(sent[m.time_usec], rel=1e-6, abs=1e-3)
    finally:
        rig.close()


def test_bad_echo_rates_are_refused() -> None:
    for bad in (-1.0, float("nan"), 5000.0):
        with pytest.raises(ValueError, match="motor echo rate"):
            CompanionSettings(motor_echo_hz=bad)
