"""The rolling task and the operator's requests as values: snapshots in, outputs out, no sockets."""

from __future__ import annotations

from typing import Any

import pytest

from companion.airframe.loader import load_airframe
from companion.control.allocation import PairAllocation, wrench_from_pair_forces
from companion.control.roll_control import RollGains, RollPIState
from companion.control.roll_supervisor import RollLimits
from companion.pair import gcs_requests as g
from companion.pair.gcs_requests import GcsRequests, PairStatus
from companion.pair.procedures import Report
from companion.pair.rate_loop import (
    Demand,
    ImuSample,
    LoopInput,
    LoopLimits,
    LoopOutput,
    RateLoop,
    RollFinished,
    SetpointLost,
)
from companion.pair.state import CobotFacts, Guards, PairConfig, PairFacts
from mavlink_dialect import loader, pair_frames
from mavlink_dialect.generated import shapeshifter as d

CFG = load_airframe("titan")
ALLOC = PairAllocation.from_config(CFG)
KT = CFG.cobot.k_t(CFG.world)
J_CONTACT = CFG.pair_inertia_kg_m2()[1] + CFG.pair_mass_kg() * CFG.pair.cylinder_radius_m**2
TOP, BASE = 0, 1


def _loop() -> RateLoop:
    return RateLoop(CFG, RollGains(), RollLimits(), LoopLimits())


def _tau_y(out: LoopOutput) -> float:
    """tau_y in P of the commanded speeds (top pushes +, base pushes -, paper pair order)."""
    assert out.motors is not None
    n_top, n_base = out.motors.speeds_rad_s[TOP], out.motors.speeds_rad_s[BASE]
    f = tuple(
        KT * n_top[pair_frames.PAIR_TO_TOP_PX4[k]] ** 2 - KT * n_base[pair_frames.PAIR_TO_BASE_PX4[k]] ** 2
        for k in range(4)
    )
    _, tau = wrench_from_pair_forces(ALLOC, (f[0], f[1], f[2], f[3]))
    return tau[1]


def _step(loop: RateLoop, k: int, omega_y: float, demand: Demand, **kw: Any) -> LoopOutput:
    """Sample k (4 ms apart) of the base's IMU (its FRD is P) turning at ``omega_y``."""
    config = kw.pop("configuration", PairConfig.ROLLING)
    imu = ImuSample(1_000_000 + 4000 * k, (0.0, omega_y, 0.0), 1.0 + 0.004 * k)
    return loop.step(LoopInput(imu, demand, config, TOP, BASE, **kw))


def test_a_distance_roll_on_a_wheel_finishes_on_its_goal() -> None:
    loop = _loop()
    loop.roll.roll_distance(0.5, 1.5, 1.0)
    omega, travelled = 0.0, 0.0
    events: list[RollFinished | SetpointLost] = []
    for k in range(2000):
        out = _step(loop, k, omega, Demand.ROLL)
        events += out.events
        if any(isinstance(e, RollFinished) for e in out.events):
            break
        omega += 0.004 * (_tau_y(out) - 0.01 * omega) / J_CONTACT
        travelled += omega * CFG.pair.cylinder_radius_m * 0.004
    assert [type(e) for e in events] == [RollFinished]
    assert events[0].reason.startswith("roll done: 0.50 m goal")
    assert travelled == pytest.approx(0.5, rel=0.02)
    assert loop.roll.mode == "idle"
    assert loop.steps == k + 1


def test_a_roll_that_comes_to_rest_leaves_no_torque_held_against_the_ground() -> None:
    """Rolled against soft ground (C_rr 0.25: 0.12 N m of resistance), the integral carries the
    rolling torque; once at rest the ground holds the pair, so HOLD starts from zero torque."""
    loop = _loop()
    loop.roll.roll_distance(0.5, 1.0, 1.0)
    resist_Nm = 0.25 * CFG.pair_mass_kg() * CFG.world.gravity_m_s2 * CFG.pair.cylinder_radius_m
    omega, finished, held = 0.0, -1, []
    for k in range(3000):
        out = _step(loop, k, omega, Demand.ROLL if finished < 0 else Demand.HOLD)
        if finished < 0 and k > 200:
            held.append(loop.gains.ki_Nm_rad[1] * loop.pi.integral_rad[1])
        if any(isinstance(e, RollFinished) for e in out.events):
            finished = k
            assert loop.pi == RollPIState()
        tau = _tau_y(out)
        if omega == 0.0 and abs(tau) <= resist_Nm:
            continue  # static: the ground holds it
        sgn = 1.0 if (omega > 0.0 or (omega == 0.0 and tau > 0.0)) else -1.0
        new = omega + 0.004 * (tau - sgn * resist_Nm) / J_CONTACT
        omega = 0.0 if new * sgn < 0.0 else new
        if finished >= 0 and k > finished + 50:
            break
    assert finished > 0
    assert max(held) > 0.5 * resist_Nm  # while rolling the integral carried the resistance
    assert abs(_tau_y(_step(loop, k + 1, 0.0, Demand.HOLD, configuration=PairConfig.DOCKED))) < 1e-3
    assert omega == 0.0


def test_hold_opposes_a_push_and_the_other_demands_are_plain_speeds() -> None:
    loop = _loop()
    assert _tau_y(_step(loop, 0, 0.3, Demand.HOLD, configuration=PairConfig.DOCKED)) < -0.1
    assert _step(loop, 1, 0.3, Demand.NONE).motors is None
    wait = _step(loop, 2, 0.3, Demand.WAIT_ARMED).motors
    assert wait is not None
    assert wait.speeds_rad_s == ((0.0,) * 4, (0.0,) * 4)
    assert not wait.zero_torque
    zero = _step(loop, 3, 0.3, Demand.ZERO_TORQUE).motors
    assert zero is not None
    assert zero.zero_torque
    lift = (100.0, 100.0, 100.0, 100.0)
    direct = _step(loop, 4, 0.0, Demand.DIRECT, direct_rad_s=(lift, (0.0,) * 4)).motors
    assert direct is not None
    assert direct.speeds_rad_s[TOP] == lift
    rate = _step(loop, 5, 0.0, Demand.RATE, rate_P_rad_s=(0.0, 0.5, 0.0))
    assert _tau_y(rate) > 0.0


def test_the_gyro_bias_is_learnt_only_when_the_pair_says_it_is_at_rest() -> None:
    loop = _loop()
    for k in range(250):
        _step(loop, k, 0.01, Demand.DIRECT, configuration=PairConfig.DOCKED)
    assert loop.bias.bias_P_rad_s == (0.0, 0.0, 0.0)
    for k in range(250, 500):
        _step(loop, k, 0.01, Demand.DIRECT, configuration=PairConfig.DOCKED, learn_bias=True)
    assert loop.bias.bias_P_rad_s[1] == pytest.approx(0.01, rel=0.01)
    assert loop.omega_P is not None
    assert abs(loop.omega_P[1]) < 1e-4


def test_a_quiet_setpoint_stream_is_an_event_once() -> None:
    loop = _loop()
    loop.roll.set_rate((0.0, 1.0, 0.0), 1.0)
    lost = [
        e for k in range(400) for e in _step(loop, k, 0.0, Demand.ROLL).events if isinstance(e, SetpointLost)
    ]
    assert len(lost) == 1
    assert "no ROLL_SETPOINT for 1.0 s" in lost[0].reason


def test_a_sample_the_law_refuses_is_counted_and_sends_nothing() -> None:
    loop = _loop()
    out = _step(loop, 0, float("nan"), Demand.HOLD, configuration=PairConfig.DOCKED)
    assert out.motors is None
    assert loop.bad_samples == 1


# ----------------------------------------------------------------------------- GCS requests


def _msg(name: str, *args: Any) -> Any:
    """A message as the companion decodes it (from the GCS, sysid 255 / compid 190)."""
    tx, rx = loader.new_codec(255, 190), loader.new_codec(191, 191)
    return rx.decode(bytearray(getattr(tx, f"{name}_encode")(*args).pack(tx)))


def _status(config: PairConfig, latched: str | None = None, mode: str = "idle") -> PairStatus:
    cobot = [CobotFacts(s, True, True, True, 0.0, 80.0, True, s == 2) for s in (1, 2)]
    return PairStatus(config, 1, 0, 0, (1, 2), PairFacts(tuple(cobot), 1, 0, 0.0), mode, latched)


def _requests() -> GcsRequests:
    return GcsRequests(191, Guards(), _loop().roll)


def test_a_roll_distance_from_docked_enters_rolling_then_rolls() -> None:
    msg = _msg("command_long", 191, 191, loader.CMD_ROLL_DISTANCE, 0, 2.0, 1.0, 0, 0, 0, 0, 0)
    actions = _requests().handle(msg, _status(PairConfig.DOCKED), 5.0)
    assert [type(a) for a in actions] == [g.Enter, g.RollDistance, g.ClearLatch, g.Ack, Report]
    assert actions[0] == g.Enter(PairConfig.ROLLING, "requested ROLLING")
    assert actions[3] == g.Ack(loader.CMD_ROLL_DISTANCE, d.MAV_RESULT_ACCEPTED, 255, 190)


def test_refusals_are_values_with_their_reason() -> None:
    req = _requests()
    bad = _msg("command_long", 191, 191, loader.CMD_SET_CONFIGURATION, 0, 2.5, 0, 0, 0, 0, 0, 0)
    actions = req.handle(bad, _status(PairConfig.DOCKED), 5.0)
    assert [type(a) for a in actions] == [g.Count, g.Ack, Report]
    ack, report = actions[1], actions[2]
    assert isinstance(ack, g.Ack)
    assert ack.result == d.MAV_RESULT_DENIED
    assert isinstance(report, Report)
    assert "unknown configuration 2.5" in report.text
    # A moving setpoint after a stop the operator did not ask for: refused, reported once a second.
    sp = _msg("shapeshifter_roll_setpoint", 191, 191, 0, 0.0, 1.0, 0.0)
    latched = _status(PairConfig.DOCKED, latched="safety stop: link lost")
    first = req.handle(sp, latched, 6.0)
    again = req.handle(sp, latched, 6.5)
    assert first[0] == g.Count("refusals")
    said = first[1]
    assert isinstance(said, Report)
    assert "the roll stopped (safety stop: link lost)" in said.text
    assert again == [g.Count("refusals")]
    zero = _msg("shapeshifter_roll_setpoint", 191, 191, 0, 0.0, 0.0, 0.0)
    assert req.handle(zero, _status(PairConfig.DOCKED), 7.0) == [g.Count("zero_setpoints_ignored")]


def _delayed_wheel_rms(loop_delay_s: float, delay_each_way_s: float = 0.05) -> float:
    """rms error about 1.5 rad/s over 10 s of a wheel behind ``delay_each_way_s`` up and down
    (and a 40 ms motor lag), the loop told its round trip is ``loop_delay_s``."""
    loop = _loop()
    loop.roll.roll_distance(100.0, 1.5, 1.0)
    lag = round(delay_each_way_s / 0.004)
    omega, motor = 0.0, 0.0
    seen: list[float] = [0.0] * lag  # gyro samples on their way up
    sent: list[float] = [0.0] * lag  # torques on their way down
    errors = []
    for k in range(3750):
        seen.append(omega)
        imu = ImuSample(1_000_000 + 4000 * k, (0.0, seen.pop(0), 0.0), 1.0 + 0.004 * k)
        out = loop.step(LoopInput(imu, Demand.ROLL, PairConfig.ROLLING, TOP, BASE, loop_delay_s=loop_delay_s))
        sent.append(_tau_y(out))
        motor += 0.1 * (sent.pop(0) - motor)
        omega += 0.004 * (motor - 0.004 * (1 if omega > 0 else -1)) / J_CONTACT
        if k > 1250:
            errors.append(omega - 1.5)
    return (sum(e * e for e in errors) / len(errors)) ** 0.5


def test_the_gains_come_down_with_a_long_loop_delay() -> None:
    """70 ms each way (50 +- 20 ms with the order kept is about that): the default gains
    oscillate by +-4 rad/s; scaled for the measured 0.14 s round trip the pair tracks its rate."""
    assert _delayed_wheel_rms(0.0, 0.07) > 1.0
    assert _delayed_wheel_rms(0.14, 0.07) < 0.01
    loop = _loop()
    _step(loop, 0, 0.0, Demand.HOLD, configuration=PairConfig.DOCKED, loop_delay_s=0.1)
    assert loop.gains_in_use.kp_Nm_s_rad[1] == pytest.approx(0.6 * 0.4)
    assert loop.gains_in_use.ki_Nm_rad[1] == pytest.approx(1.5 * 0.16)
    _step(loop, 1, 0.0, Demand.HOLD, configuration=PairConfig.DOCKED, loop_delay_s=0.002)
    assert loop.gains_in_use == loop.gains  # a short round trip: the gains as tuned
