"""End to end, a Cobot link cut mid-roll through the fault-injection proxy (issue 11, item 3).

The real SITL (lockstep) and companion as subprocesses; ``NetemProxy`` between the SITL's Cobot 2
(the base, index 1) API link and the companion. The pair rolls; the link is cut both ways for 3 s
of the proxy's clock. Promised, and checked on vehicle time:

* the safety stop within the watchdog's limit, said in the stop's reason (0.2 s of vehicle time,
  up to its 1 s cap when the link was late lately), plus 0.1 s, of the cut: the companion brakes
  the pair to rest on the rate ramp with its PI on Cobot 1's IMU (the one still there), and
  Cobot 2, which hears nothing, brakes with its own rotors on its motor-command timeout; then zero torque
  (SHAPESHIFTER_MOTOR_COMMAND with ZERO_TORQUE, zero speeds, to both Cobots) once at rest. The
  cut's vehicle time is the newest HIGHRES_IMU that crossed the proxy before it (decoded from the
  proxy's own trace); the brake's is when its STATUSTEXT was heard; the zero torque's is the time
  stamp of the first such command (the companion copies every command to the GCS,
  ``--motor-echo-hz 250``); the pair stops within 0.35 m of where it was at the cut;
* after the cut the pair stays DOCKED, docked, with zero torque, and refuses a moving setpoint
  stream with the reason, until the operator asks to roll (ROLL_DISTANCE); then it rolls again.
"""

from __future__ import annotations

import math
import re
from typing import Any

import pytest
from pair_rig import COMPANION, ZERO_TORQUE, PairRig

from companion.pair.state import PairConfig
from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as d
from sitl_models.netem import Direction, NetemSettings

pytestmark = [pytest.mark.sitl, pytest.mark.slow, pytest.mark.timeout(900)]

CUT_S = 3.0
RATE_RAD_S = 1.5


def _crossed_imu_time_s(rig: PairRig, index: int, before_s: float) -> float:
    """The newest HIGHRES_IMU time (s) that crossed the proxy of Cobot ``index`` before ``before_s``."""
    codec = loader.new_codec(0, 0)
    newest = -math.inf
    for dv in rig.proxies[index].deliveries():
        if dv.direction is not Direction.UP or dv.release.arrived_s >= before_s:
            continue
        for m in codec.parse_buffer(dv.release.data) or []:
            if m.get_type() == "HIGHRES_IMU":
                newest = max(newest, m.time_usec * 1e-6)
    return newest


def test_a_cobot_link_cut_mid_roll_stops_the_pair_until_the_operator_asks(tmp_path: Any) -> None:
    rig = PairRig(tmp_path, netem={1: NetemSettings()}, companion_args=["--motor-echo-hz", "250"])
    echoes: list[tuple[float, int, int, float]] = []  # (vehicle time s, target sysid, flags, max speed)
    omega: list[tuple[float, float]] = []  # leading IMU (top, sysid 1): (vehicle time s, omega_y_P)

    def record(m: Any) -> None:
        t, s = m.get_type(), m.get_srcSystem()
        if t == "SHAPESHIFTER_MOTOR_COMMAND" and s == COMPANION:
            echoes.append((m.time_usec * 1e-6, m.target_system, m.flags, max(m.rotor_speed)))
        elif t == "HIGHRES_IMU" and s == 1:
            omega.append((m.time_usec * 1e-6, -m.ygyro))  # top FRD: y_top = -y_P

    rig.hooks.append(record)
    try:
        rig.wait_ready()
        rig.dock()
        rig.roll(50.0, RATE_RAD_S)
        t_rolling = rig.t_vehicle_s
        rig.wait(lambda: rig.t_vehicle_s > t_rolling + 3.0, 10, "3 s of rolling")
        assert rig.config() == PairConfig.ROLLING
        assert omega[-1][1] == pytest.approx(RATE_RAD_S, abs=0.2)

        # Cut Cobot 2's link both ways.
        proxy = rig.proxies[1]
        texts_before = len(rig.texts)
        cut_at = proxy.now_s()
        xs, ys = rig.axis_xy()
        proxy.cut(CUT_S, "both")
        rig.wait(lambda: rig.said(COMPANION, "braking to rest", texts_before), 10, "the safety stop")
        t_cut = _crossed_imu_time_s(rig, 1, cut_at)
        t_brake, said = next(
            (t, x) for s, x, t in rig.texts[texts_before:] if s == COMPANION and "braking" in x
        )
        reaction_s = t_brake - t_cut
        assert said.endswith("braking to rest on Cobot 1's IMU")
        rig.wait(lambda: rig.config() == PairConfig.DOCKED, 5, "DOCKED after the stop")
        rig.wait(lambda: rig.said(COMPANION, "zero torque to both", texts_before), 10, "at rest: zero torque")
        # The first zero-torque commands go out on the loop's next IMU sample, after the text.
        rig.wait(lambda: {e[1] for e in echoes if e[2] & ZERO_TORQUE} == {1, 2}, 5,
                 "zero-torque commands to both Cobots copied to the GCS")  # fmt: skip
        zero = [e for e in echoes if e[2] & ZERO_TORQUE]
        t_zero = zero[0][0]
        assert {e[1] for e in zero if e[0] <= t_zero + 0.05} == {1, 2}  # to both Cobots
        assert all(e[3] == 0.0 for e in zero)
        print(f"cut: braking {reaction_s:.3f} s of vehicle time after the cut, zero torque at rest "
              f"{t_zero - t_cut:.3f} s after it; {said!r}")  # fmt: skip
        # Within the watchdog's limit, said in the stop's reason: 0.2 s of the other Cobot's time,
        # more (up to its 1 s cap) when the link was late lately, as under a loaded machine.
        limit = re.search(r"\(limit (\d+\.\d+)\)", said)
        assert limit is not None, said
        limit_s = float(limit.group(1))
        assert 0.2 <= limit_s <= 1.0, said
        assert 0.0 < reaction_s <= limit_s + 0.1, (t_cut, t_brake, said)
        t_stop = rig.t_vehicle_s

        # The cut ends (on the proxy's clock); the links come back, the pair stays stopped.
        rig.wait(lambda: proxy.now_s() > cut_at + CUT_S, 1e6, "the end of the cut", wall_s=120)
        rig.wait(lambda: rig.said(COMPANION, "links and leading IMU back", texts_before), 30,
                 "the links back")  # fmt: skip
        c = proxy.counters
        assert c[Direction.UP].cut > 0
        assert c[Direction.DOWN].cut > 0
        # Where it stopped (braked by the companion on Cobot 1 and by Cobot 2 on its own).
        rig.wait(lambda: abs(omega[-1][1]) < 0.02, 120, "the pair at rest")
        t_rest = rig.t_vehicle_s
        rig.pump(0.3)
        xr, yr = rig.axis_xy()
        stop_m = math.hypot(xr - xs, yr - ys)
        print(
            f"cut: stopped {stop_m:.2f} m from where it was at the cut, at rest {t_rest - t_stop:.1f} s later"
        )
        assert stop_m < 0.35
        # A moving setpoint stream (as a GCS whose operator did not ask again) is refused.
        texts_refused = len(rig.texts)
        t_stream = rig.t_vehicle_s
        while rig.t_vehicle_s < t_stream + 1.5:
            rig.gcs.mav.shapeshifter_roll_setpoint_send(COMPANION, COMPANION, 0, 0.0, RATE_RAD_S, 0.0)
            rig.wait(lambda t=rig.t_vehicle_s: rig.t_vehicle_s > t + 0.1, 1.0, "0.1 s")
        rig.pump(0.3)
        assert rig.said(COMPANION, "roll setpoint refused: the roll stopped (safety stop", texts_refused)
        assert rig.config() == PairConfig.DOCKED
        conf = rig.last[(COMPANION, "SHAPESHIFTER_CONFIGURATION")]
        assert conf.safety_stop == 1
        for sysid in (1, 2):
            assert rig.last[(sysid, "SHAPESHIFTER_DOCK_STATUS")].docked == 1
        asked = rig.t_vehicle_s
        after_stop = [e for e in echoes if t_zero <= e[0] <= asked]
        assert after_stop
        assert all(e[2] & ZERO_TORQUE and e[3] == 0.0 for e in after_stop)  # zero torque until asked
        xa, ya = rig.axis_xy()
        assert math.hypot(xa - xr, ya - yr) < 0.05  # it did not move again by itself

        # The operator asks: it rolls again (1 m).
        rolled_before = conf.rolled_distance
        rig.roll(1.0, 1.0)
        rig.wait(lambda: rig.config() == PairConfig.DOCKED, 30, "the 1 m roll done")
        rig.pump(0.3)
        rolled = rig.last[(COMPANION, "SHAPESHIFTER_CONFIGURATION")].rolled_distance - rolled_before
        xe, ye = rig.axis_xy()
        truth = math.hypot(xe - xa, ye - ya)
        print(f"cut: rolled again {truth:.3f} m (companion {rolled:.3f} m)")
        assert rolled == pytest.approx(1.0, rel=0.05)
        assert truth == pytest.approx(1.0, rel=0.1)
        assert any(not e[2] & ZERO_TORQUE for e in echoes if e[0] > asked)
        assert rig.last[(COMPANION, "SHAPESHIFTER_CONFIGURATION")].safety_stop == 0
        assert rig.ack(COMPANION, loader.CMD_ROLL_DISTANCE) == d.MAV_RESULT_ACCEPTED
    finally:
        rig.close()
