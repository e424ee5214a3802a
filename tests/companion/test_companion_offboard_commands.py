"""Offboard streams (type masks, rate, pre-stream), command retries, procedure refusals."""

from __future__ import annotations

import itertools
import math

import pytest

from companion.pair.approach import ApproachReference, approach_step
from companion.pair.procedures import (
    Command,
    DirectSpeeds,
    Docking,
    DockingParams,
    Finished,
    MotorHold,
    Offboard,
    PairSense,
    RateControl,
)
from companion.pair.undocking import Undocking
from companion.px4.commands import RESULT_TIMEOUT, CommandSender
from companion.px4.offboard import (
    TYPE_MASK_POSITION,
    TYPE_MASK_VELOCITY,
    OffboardSetpoint,
    OffboardStream,
    position_target_args,
)
from companion.px4.vehicle_view import CobotView
from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as d


def test_type_masks_are_px4s() -> None:
    assert TYPE_MASK_POSITION == 0x9F8
    assert TYPE_MASK_VELOCITY == 0x9C7
    assert OffboardSetpoint((1.0, 2.0, -3.0), 0.5).type_mask == 0x9F8
    assert OffboardSetpoint((0.5, 0.0, 0.0), 0.0, velocity=True).type_mask == 0x9C7
    with pytest.raises(ValueError, match="finite"):
        OffboardSetpoint((math.nan, 0.0, 0.0), 0.0)
    with pytest.raises(ValueError, match=r"2\.\.200"):
        OffboardStream(rate_hz=1.0)


def test_stream_rate_and_prestream() -> None:
    s = OffboardStream(rate_hz=25.0, prestream_s=0.5)
    assert not s.due(0.0)
    s.set(OffboardSetpoint((0.0, 0.0, -2.0), 0.0), 10.0)
    sent = 0
    t = 10.0
    while t < 11.0:
        if s.due(t):
            s.sent(t)
            sent += 1
        assert s.prestreamed(t) == (t - 10.0 >= 0.5)
        t += 0.001
    assert sent == pytest.approx(25, abs=1)
    s.set(OffboardSetpoint((1.0, 0.0, -2.0), 0.0), 11.0)  # retarget keeps the pre-stream
    assert s.prestreamed(11.0)
    s.stop()
    assert not s.due(12.0)


def test_command_retries_then_times_out_and_acks_settle() -> None:
    cs = CommandSender(timeout_s=0.5, retries=3)
    tok = cs.send(0, 2, 1, d.MAV_CMD_COMPONENT_ARM_DISARM, (1.0,))
    confirmations = []
    t = 0.0
    while cs.pending(tok) and t < 5.0:
        confirmations += [pc.confirmation for pc in cs.due(t)]
        t += 0.1
    assert confirmations == [0, 1, 2, 3]
    assert cs.outcome(tok) == RESULT_TIMEOUT
    tok2 = cs.send(0, 2, 1, d.MAV_CMD_COMPONENT_ARM_DISARM, (1.0,))
    cs.due(0.0)
    assert cs.on_ack(2, d.MAV_CMD_COMPONENT_ARM_DISARM, d.MAV_RESULT_IN_PROGRESS, 0.1) is None
    assert cs.due(0.6) == []  # in progress: no resend
    assert cs.on_ack(2, d.MAV_CMD_COMPONENT_ARM_DISARM, d.MAV_RESULT_ACCEPTED, 0.7) == tok2
    assert cs.outcome(tok2) == d.MAV_RESULT_ACCEPTED
    assert cs.on_ack(9, 400, 0, 0.8) is None  # not ours


def _views() -> list[CobotView]:
    top = CobotView(
        0,
        1,
        armed=True,
        landed_state=d.MAV_LANDED_STATE_IN_AIR,
        local_ned_m=(0.0, 0.0, -2.0),
        v_ned_m_s=(0.0, 0.0, 0.0),
        lat_deg=-14.5,
        lon_deg=-40.0,
        alt_m=2.0,
        yaw_rad=0.1,
    )
    base = CobotView(
        1,
        2,
        local_ned_m=(0.0, 1.0, 0.0),
        v_ned_m_s=(0.0, 0.0, 0.0),
        lat_deg=-14.5,
        lon_deg=-40.0 + 1e-5,
        alt_m=0.0,
        yaw_rad=0.2,
    )
    return [top, base]


def test_docking_steps_and_a_refused_dock_prepare_ends_it_with_the_reason() -> None:
    views = _views()
    dock = Docking(1, 0, DockingParams(), 2574730.0)
    sense = PairSense(0.0, None)
    first = dock.step(0.0, views, sense)
    cmds = [a for a in first if isinstance(a, Command)]
    assert [(c.index, c.command, c.params) for c in cmds] == [(1, loader.CMD_DOCK_PREPARE, (1.0,))]
    # TEMPORARILY_REJECTED (retry may succeed): sent again 0.5 s after the next step, 10 times.
    t = 0.0
    for _ in range(DockingParams().prepare_retries):
        dock.on_result("dock_prepare", d.MAV_RESULT_TEMPORARILY_REJECTED)
        assert not [a for a in dock.step(t + 0.1, views, sense) if isinstance(a, Command | Finished)]
        assert not [a for a in dock.step(t + 0.5, views, sense) if isinstance(a, Command | Finished)]
        t += 0.7
        again = [a for a in dock.step(t, views, sense) if isinstance(a, Command)]
        assert [(c.index, c.command, c.params) for c in again] == [(1, loader.CMD_DOCK_PREPARE, (1.0,))]
    dock.on_result("dock_prepare", d.MAV_RESULT_TEMPORARILY_REJECTED)
    out = dock.step(t + 0.1, views, sense)
    fin = [a for a in out if isinstance(a, Finished)]
    assert fin
    assert not fin[0].ok
    assert "dock_prepare refused (MAV_RESULT 1)" in fin[0].reason
    # DENIED: at once.
    dock = Docking(1, 0, DockingParams(), 2574730.0)
    dock.step(0.0, views, sense)
    dock.on_result("dock_prepare", d.MAV_RESULT_DENIED)
    fin = [a for a in dock.step(0.1, views, sense) if isinstance(a, Finished)]
    assert fin
    assert "dock_prepare refused (MAV_RESULT 2)" in fin[0].reason


def test_docking_flies_the_top_over_the_base_from_global_positions() -> None:
    views = _views()
    dock = Docking(1, 0, DockingParams(approach_height_m=1.0), 2574730.0)
    sense = PairSense(0.0, None)
    dock.step(0.0, views, sense)
    dock.on_result("dock_prepare", d.MAV_RESULT_ACCEPTED)
    views[1].dock_pose = True
    out = dock.step(0.1, views, sense)
    assert isinstance(out[0], Offboard)  # pre-stream at the top's own position
    out = dock.step(0.8, views, sense)
    assert any(isinstance(a, Command) and a.command == d.MAV_CMD_DO_SET_MODE for a in out)
    views[0].custom_mode = 6 << 16
    dock.step(0.9, views, sense)
    east = math.radians(1e-5) * 2574730.0 * math.cos(math.radians(-14.5))
    goal = (0.0, east, -1.0)  # 1 m above the base (alt 0)
    start = views[0].local_ned_m
    assert start is not None
    p = DockingParams()
    # The setpoint moves along the line to the approach point, its speed fed forward, within the
    # path's speed and acceleration, and stops there (companion/pair/approach.py).
    t, sps = 0.9, []
    while t < 12.0:
        t += 0.04
        out = dock.step(t, views, sense)
        sps += [a.setpoint for a in out if isinstance(a, Offboard) and a.setpoint is not None]
    assert sps[-1].ned == pytest.approx(goal, abs=1e-9)
    assert sps[-1].v_ff_ned_m_s == (0.0, 0.0, 0.0)
    assert sps[-1].yaw_rad == pytest.approx(0.2)
    speeds = [math.sqrt(sum(v * v for v in sp.v_ff_ned_m_s or (0.0, 0.0, 0.0))) for sp in sps]
    assert max(speeds) == pytest.approx(p.approach_speed_m_s)
    assert all(b - a <= p.approach_accel_m_s2 * 0.04 + 1e-9 for a, b in itertools.pairwise(speeds))
    line = [g - s0 for g, s0 in zip(goal, start, strict=True)]
    for sp in sps[1:-1]:  # on the line, the feedforward along it
        rel = [x - s0 for x, s0 in zip(sp.ned, start, strict=True)]
        along = math.dist(rel, (0, 0, 0)) / math.dist(line, (0, 0, 0))
        assert math.dist(rel, [c * along for c in line]) < 1e-9
        assert sp.type_mask == 0x9C0  # position and velocity, no acceleration, no yaw rate
    arrival = next(i for i, sp in enumerate(sps) if math.dist(sp.ned, goal) < 1e-9)
    t_path = arrival * 0.04
    v, a = p.approach_speed_m_s, p.approach_accel_m_s2
    assert t_path == pytest.approx(math.dist(goal, start) / v + v / a, abs=0.2)  # the trapezoid, 25 Hz steps


def test_undocking_refuses_to_release_until_upright() -> None:
    views = _views()
    und = Undocking(1, 0, DockingParams(), 2574730.0, lift_speed_rad_s=500.0)
    und.step(0.0, views, PairSense(0.0, (0.0, 0.0, 0.0)))
    out = und.step(0.1, views, PairSense(4.0, (0.0, 0.0, 0.0)))  # 4 rad: 2.28 short of a turn
    assert not any(isinstance(a, Command) for a in out)
    rate = next(a for a in out if isinstance(a, RateControl))
    assert rate.omega_des_P_rad_s is not None
    assert rate.omega_des_P_rad_s[1] > 0  # on toward 2 pi, the shorter way
    t = 0.2
    out = []
    for _ in range(20):
        out += und.step(t, views, PairSense(2 * math.pi + 0.01, (0.0, 0.0, 0.0)))
        t += 0.04
    assert any(isinstance(a, Command) and a.command == loader.CMD_PEM and a.params[0] == 0.0 for a in out)


def test_undocking_hands_the_lifted_top_back_by_a_mode_change_not_a_disarm() -> None:
    views = _views()
    top, base = views
    top.docked = base.docked = True
    top.custom_mode = 6 << 16
    und = Undocking(1, 0, DockingParams(), 2574730.0, lift_speed_rad_s=500.0)
    sense = PairSense(0.0, (0.0, 0.0, 0.0))
    out: list[object] = []
    t = 0.0
    while und.phase != "lift" and t < 5.0:  # upright, release, disarm the base
        out += und.step(t, views, sense)
        for c in (a for a in out if isinstance(a, Command)):
            und.on_result(c.tag, d.MAV_RESULT_ACCEPTED)
        t += 0.04
    assert und.phase == "lift"
    lift = und.step(t + 0.6, views, sense)
    speeds = next(a for a in lift if isinstance(a, DirectSpeeds))
    assert speeds.speeds_rad_s == (500.0, 500.0, 500.0, 500.0)  # equal: no torque
    top.docked = False  # the interface opened
    free = und.step(t + 0.7, views, sense)
    assert DirectSpeeds(0, None) in free
    assert MotorHold(0, False) in free
    cmds = [a for a in free if isinstance(a, Command)]
    assert [(c.index, c.command, c.params[1]) for c in cmds] == [(0, d.MAV_CMD_DO_SET_MODE, 6.0)]
    assert not any(isinstance(a, Command) and a.command == d.MAV_CMD_COMPONENT_ARM_DISARM and a.index == 0
                   for a in out + lift + free)  # fmt: skip
    # It climbs once the mode change is accepted and it is up.
    assert und.phase == "climb"
    und.on_result("offboard", d.MAV_RESULT_ACCEPTED)
    top.local_ned_m = (0.0, 0.0, -3.4)
    nxt = und.step(t + 2.0, views, sense)
    assert und.phase == "base_right"
    assert any(isinstance(a, Command) and a.command == loader.CMD_DOCK_PREPARE for a in nxt)


def test_a_velocity_feedforward_rides_on_a_position_setpoint_only() -> None:
    sp = OffboardSetpoint((1.0, 2.0, -3.0), 0.0, v_ff_ned_m_s=(0.5, 0.0, 0.1))
    args = position_target_args(sp, 0, 1, 1)
    assert args[4] == 0x9C0
    assert args[5:11] == (1.0, 2.0, -3.0, 0.5, 0.0, 0.1)
    with pytest.raises(ValueError, match="needs a position setpoint"):
        OffboardSetpoint((0.0, 0.0, 0.0), 0.0, velocity=True, v_ff_ned_m_s=(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="feedforward must be finite"):
        OffboardSetpoint((0.0, 0.0, 0.0), 0.0, v_ff_ned_m_s=(math.nan, 0.0, 0.0))


def test_the_approach_path_follows_a_moving_target_once_there_and_refuses_bad_limits() -> None:
    ref = ApproachReference((0.0, 0.0, 0.0))
    for _ in range(200):
        ref = approach_step(ref, (0.1, 0.0, 0.0), 0.5, 0.5, 0.04)
    assert ref.arrived
    assert ref.p_ned_m == (0.1, 0.0, 0.0)
    moved = approach_step(ref, (0.12, 0.01, 0.0), 0.5, 0.5, 0.04)  # the estimates' noise
    assert moved == ApproachReference((0.12, 0.01, 0.0), (0.0, 0.0, 0.0), True)
    with pytest.raises(ValueError, match="must be > 0"):
        approach_step(ref, (0.0, 0.0, 0.0), 0.0, 0.5, 0.04)
