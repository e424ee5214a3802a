"""Bad input and lost links, through real UDP sockets (the companion in-process, vehicle time).

* NaN / infinite SHAPESHIFTER_ROLL_SETPOINT or ROLL_DISTANCE: refused with a reason, counted; a
  roll under way goes on at the last good setpoint.
* SET_CONFIGURATION with a value that is not a configuration (or not a sysid): DENIED +
  STATUSTEXT, nothing changes (2.5 is not DOCKED, -0.5 is not SINGLE_FLIGHT).
* A Cobot link that drops mid-roll: zero torque to both, reported; when it comes back the pair
  stays stopped (zero torque, setpoints refused with the reason) until the operator asks.
* A GCS that disappears: a roll by rate stops after the setpoint hold time and stays stopped
  when the stream comes back; a zero-rate stream never starts a roll nor delays a stop.
"""

from __future__ import annotations

import math
from typing import Any

import pytest
from docked_wheel import Wheel, docked_rig  # noqa: F401 (the rig fixture)
from test_companion_app import CFG, Rig, _gcs_command, state

from companion.pair.state import PairConfig
from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as d

ZERO_TORQUE = d.SHAPESHIFTER_MOTOR_FLAG_ZERO_TORQUE


def _last_commands(rig: Rig) -> list[Any]:
    return [v.of_type("SHAPESHIFTER_MOTOR_COMMAND")[-1] for v in rig.v]


def test_nan_and_inf_roll_inputs_are_refused_and_the_roll_goes_on(rig: Rig) -> None:
    run = Wheel(rig)
    pair = rig.companion.pair
    # From DOCKED a NaN setpoint starts nothing.
    rig.gcs.send("shapeshifter_roll_setpoint", 191, 191, 0, 0.0, math.nan, 0.0)
    run.step(5)
    assert state(rig) == PairConfig.DOCKED
    assert pair.counters["bad_setpoints"] == 1
    run.step(100, setpoint=1.0)
    assert state(rig) == PairConfig.ROLLING
    assert rig.omega_y > 0.3
    # Mid-roll: NaN and infinite setpoints, infinite / NaN ROLL_DISTANCE.
    for bad in ((math.nan, 1.0, 0.0), (0.0, math.inf, 0.0), (0.0, 1.0, -math.inf)):
        rig.gcs.send("shapeshifter_roll_setpoint", 191, 191, 0, *bad)
    _gcs_command(rig, loader.CMD_ROLL_DISTANCE, math.inf, 1.0)
    _gcs_command(rig, loader.CMD_ROLL_DISTANCE, 2.0, math.nan)
    run.step(5)
    assert pair.counters["bad_setpoints"] == 1 + 5
    assert run.acks() == [d.MAV_RESULT_DENIED, d.MAV_RESULT_DENIED]
    assert sum("roll distance refused: distance and rate must be finite" in t for t in run.said) == 2
    assert any(t.startswith("roll setpoint refused: not finite") for t in run.said)
    # Nothing lost: the roll keeps its last good setpoint and the pair keeps turning at it.
    assert state(rig) == PairConfig.ROLLING
    assert (pair.roll.mode, pair.roll.omega_target) == ("setpoint", (0.0, 1.0, 0.0))
    run.step(200, setpoint=1.0)
    assert rig.omega_y == pytest.approx(1.0, abs=0.05)


@pytest.mark.parametrize("value", [9.0, -1.0, 2.5, -0.5, 3.7, math.nan, math.inf, 1e9])
def test_set_configuration_with_an_unknown_value_is_denied(rig: Rig, value: float) -> None:
    run = Wheel(rig)
    _gcs_command(rig, loader.CMD_SET_CONFIGURATION, value)
    rig.gcs.send("command_int", 191, 191, 0, loader.CMD_SET_CONFIGURATION, 0, 0, value, 0, 0, 0, 0, 0, 0)
    run.step(5)
    assert run.acks() == [d.MAV_RESULT_DENIED, d.MAV_RESULT_DENIED]
    said = [t for t in run.said if "unknown configuration" in t]
    assert len(said) == 2
    assert "0 SINGLE_FLIGHT, 1 DOCKING, 2 DOCKED, 3 ROLLING, 4 UNDOCKING" in said[0]
    assert state(rig) == PairConfig.DOCKED  # neither undocking (-0.5) nor rolling (3.7)
    assert rig.companion.pair.transitions[-1][1] == "DOCKED"


def test_set_configuration_with_a_sysid_that_is_not_one_is_denied(rig: Rig) -> None:
    run = Wheel(rig)
    _gcs_command(rig, loader.CMD_SET_CONFIGURATION, PairConfig.ROLLING, 0, 0, 1.5)
    _gcs_command(rig, loader.CMD_SET_CONFIGURATION, PairConfig.ROLLING, 0, 0, math.nan)
    run.step(5)
    assert run.acks() == [d.MAV_RESULT_DENIED, d.MAV_RESULT_DENIED]
    assert any("no Cobot with sysid 1.5" in t for t in run.said)
    assert any("no Cobot with sysid nan" in t for t in run.said)
    assert state(rig) == PairConfig.DOCKED


def test_a_link_that_drops_mid_roll_stops_both_and_stays_stopped_when_it_returns(rig: Rig) -> None:
    run = Wheel(rig)
    pair = rig.companion.pair
    run.step(100, setpoint=1.0)
    assert state(rig) == PairConfig.ROLLING
    assert rig.omega_y > 0.3
    # Cobot 2 falls silent for 0.4 s; the GCS keeps streaming. The pair is braked on the rate
    # ramp with the PI on Cobot 1's IMU (the commands still reach both).
    omega_at_fault, rolled_at_fault = rig.omega_y, pair.roll.distance_m
    run.step(100, setpoint=1.0, imu=(0,), links=(0,))
    assert state(rig) == PairConfig.DOCKED
    assert pair.safety_stop
    assert any(
        "link to Cobot 2 quiet" in t and t.endswith("braking to rest on Cobot 1's IMU") for t in run.said
    )
    # It comes back; the GCS still streams 1 rad/s: the pair stays stopped, zero torque to both
    # once at rest.
    run.step(250, setpoint=1.0)
    assert abs(rig.omega_y) < 0.05
    stopped_in_m = pair.roll.distance_m - rolled_at_fault
    ramp_m = omega_at_fault**2 * CFG.pair.cylinder_radius_m / (2 * 3.0)  # the 3 rad/s^2 ramp's
    assert 0.0 < stopped_in_m < ramp_m + omega_at_fault * CFG.pair.cylinder_radius_m * 0.25
    assert any(
        t.startswith("safety stop: the pair is at rest") and t.endswith("zero torque to both")
        for t in run.said
    )
    assert state(rig) == PairConfig.DOCKED
    assert pair.safety_stop
    for cmd in _last_commands(rig):
        assert cmd.flags & ZERO_TORQUE
        assert list(cmd.rotor_speed) == [0.0, 0.0, 0.0, 0.0]
    assert rig.motor_torque_y() == 0.0
    assert any("links and leading IMU back; the pair stays stopped" in t for t in run.said)
    refused = [t for t in run.said if t.startswith("roll setpoint refused: the roll stopped (safety stop")]
    assert 1 <= len(refused) <= 2  # a stream's refusal (1.2 s of it): reported at most once a second
    assert pair.counters["refusals"] >= 10  # and every one counted
    assert [m for m in run.gcs if m.get_type() == "SHAPESHIFTER_CONFIGURATION"][-1].safety_stop == 1
    hb = [m for m in run.gcs if m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 191][-1]
    assert hb.system_status == d.MAV_STATE_CRITICAL
    # The operator asks: it rolls again on the stream that was refused.
    _gcs_command(rig, loader.CMD_SET_CONFIGURATION, PairConfig.ROLLING)
    run.step(200, setpoint=1.0)
    assert run.acks()[-1] == d.MAV_RESULT_ACCEPTED
    assert state(rig) == PairConfig.ROLLING
    assert not pair.safety_stop
    assert not any(c.flags & ZERO_TORQUE for c in _last_commands(rig))
    assert rig.omega_y == pytest.approx(1.0, abs=0.1)


def test_a_gcs_that_disappears_stops_a_roll_by_rate_and_it_stays_stopped(rig: Rig) -> None:
    run = Wheel(rig)
    pair = rig.companion.pair
    run.step(150, setpoint=1.0)
    assert state(rig) == PairConfig.ROLLING
    last_sp_s = pair.roll.last_setpoint_s
    # The GCS goes quiet: the last setpoint holds 1 s, then the ramp stops the pair.
    stop_s = None
    while state(rig) == PairConfig.ROLLING and run.k < 2000:
        run.step(1)
        if stop_s is None and pair.roll.mode == "stopping":
            stop_s = rig.t_us * 1e-6
    assert stop_s is not None
    assert stop_s - last_sp_s == pytest.approx(1.0, abs=0.01)
    assert state(rig) == PairConfig.DOCKED
    assert abs(rig.omega_y) < 0.05
    assert any("ROLLING -> DOCKED: roll stopped: no ROLL_SETPOINT for 1.0 s" in t for t in run.said)
    # The GCS comes back with its old stream: refused, the pair stays docked.
    run.said.clear()
    run.step(150, setpoint=1.0)
    assert state(rig) == PairConfig.DOCKED
    assert any(
        "roll setpoint refused: the roll stopped (roll stopped: no ROLL_SETPOINT" in t for t in run.said
    )
    # A command from the operator rolls again.
    _gcs_command(rig, loader.CMD_ROLL_DISTANCE, 0.5, 1.0)
    run.step(10)
    assert run.acks()[-1] == d.MAV_RESULT_ACCEPTED
    assert state(rig) == PairConfig.ROLLING


def test_zero_setpoints_neither_start_a_roll_nor_delay_the_operators_stop(rig: Rig) -> None:
    run = Wheel(rig)
    pair = rig.companion.pair
    run.step(100, setpoint=0.0)
    assert state(rig) == PairConfig.DOCKED
    assert pair.counters["zero_setpoints_ignored"] == 4
    run.step(150, setpoint=1.0)
    assert state(rig) == PairConfig.ROLLING
    # The GCS's stop: SET_CONFIGURATION DOCKED and a zero-rate stream (1.5 s).
    _gcs_command(rig, loader.CMD_SET_CONFIGURATION, PairConfig.DOCKED)
    run.step(250, setpoint=0.0)
    assert state(rig) == PairConfig.DOCKED  # at rest within 1 s, while the zero stream still runs
    assert any("ROLLING -> DOCKED: roll stopped by the operator" in t for t in run.said)
    # Not an unasked stop: a new stream rolls from DOCKED as before.
    run.step(50, setpoint=-1.0)
    assert state(rig) == PairConfig.ROLLING
