"""End to end, the pair stopped from a roll by a fault: its stopping distance, flat and on 3 deg.

The real SITL (lockstep, ``--terrain flat`` or ``slope`` at 3 deg) and companion as
subprocesses; a pymavlink GCS on the companion, and the SITL's own GCS link watched (so the
vehicles are heard while no companion runs). Truth is the pair's axis from both Cobots'
LOCAL_POSITION_NED. Two faults, one after the other, each from a roll at 1.5 rad/s (0.3 m/s):

* **the companion SIGKILLed**: each vehicle's motor-command timeout (SIM_MOTOR_TO, 0.1 s) fires
  while it is docked, and its own brake (``sitl_models/vehicle/fc/dock_brake.py``) stops the
  pair and holds it (on the slope); on flat ground its rotors then stop;
* **the leading IMU lost** (Cobot 1 told to stop streaming HIGHRES_IMU; its link stays up): the
  companion's safety stop brakes the pair on the rate ramp with its PI on Cobot 2's IMU, then
  zero torque; on the slope the pair rolls away without torque, is braked again and held.

Promised, and checked: each stop is within a bound (``STOP_BOUND_M``) of where the fault was,
and the pair then stays within 2 cm for 5 s of vehicle time. Figures printed (and recorded in
docs/reliability.md): stopping distance and time. The coasting it replaces: 1.9 m in 14.8 s.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
from pair_rig import COMPANION, PairRig

from companion.pair.state import PairConfig
from mavlink_dialect.generated import shapeshifter as d

pytestmark = [pytest.mark.sitl, pytest.mark.slow, pytest.mark.timeout(1500)]

RATE = 1.5  # rad/s: 0.3 m/s with l = 0.2 m
STOP_BOUND_M = 0.35  # 0.1 s of timeout and the 2 rad/s^2 slew: 0.03 + 0.11 m, with margin


class Truth:
    """What the SITL's own GCS link says (both Cobots), on vehicle time: the pair's axis (from
    LOCAL_POSITION_NED, 5 Hz, noise about 1 cm), its roll rate (ATTITUDE, 20 Hz) and the rotors."""

    def __init__(self, rig: PairRig) -> None:
        self.pos: dict[int, tuple[float, float, float]] = {}
        self.track: list[tuple[float, float, float]] = []  # (vehicle time, x, y) of the axis
        self.rate: list[tuple[float, int, float]] = []  # (vehicle time, sysid, body y rate)
        self.rotors: dict[int, float] = {}  # max rotor speed last reported
        rig.watch_hooks.append(self.on)

    def on(self, m: Any) -> None:
        t = m.get_type()
        s = m.get_srcSystem()
        if s not in (1, 2):
            return
        if t == "LOCAL_POSITION_NED":
            self.pos[s] = (m.time_boot_ms * 1e-3, m.x, m.y)
            if len(self.pos) == 2:
                (t1, x1, y1), (t2, x2, y2) = self.pos[1], self.pos[2]
                if abs(t1 - t2) < 0.05:
                    self.track.append((max(t1, t2), 0.5 * (x1 + x2), 0.5 * (y1 + y2)))
        elif t == "ATTITUDE":
            self.rate.append((m.time_boot_ms * 1e-3, s, m.pitchspeed))
        elif t == "ACTUATOR_OUTPUT_STATUS":
            self.rotors[s] = max(m.actuator[:4])

    def axis(self, t0_s: float, t1_s: float) -> tuple[float, float]:
        """The axis' mean position over [t0, t1] (the estimates' noise averaged)."""
        pts = [p for p in self.track if t0_s <= p[0] <= t1_s] or [
            min(self.track, key=lambda p: abs(p[0] - t0_s))
        ]
        return (sum(p[1] for p in pts) / len(pts), sum(p[2] for p in pts) / len(pts))

    def at_rest_from(self, since_s: float, rate: float = 0.02, for_s: float = 1.0) -> float | None:
        """The vehicle time after ``since_s`` from which both Cobots turn slower than ``rate``
        for ``for_s``."""
        pts = [p for p in self.rate if p[0] >= since_s]
        for k, (t, _, _) in enumerate(pts):
            window = [p for p in pts[k:] if p[0] <= t + for_s]
            if window[-1][0] < t + for_s - 0.2:
                return None
            if all(abs(w) < rate for _, _, w in window):
                return t
        return None


def _stop(rig: PairRig, truth: Truth, t_fault: float, what: str) -> tuple[float, float]:
    """Wait for the pair to stop after a fault at ``t_fault``; (distance, time) of the stop."""
    rig.wait(lambda: truth.at_rest_from(t_fault) is not None, 20, f"the pair at rest after {what}")
    t_rest = truth.at_rest_from(t_fault)
    assert t_rest is not None
    x0, y0 = truth.axis(t_fault - 0.1, t_fault + 0.1)
    x1, y1 = truth.axis(t_rest, t_rest + 1.0)
    # It stays there: 5 s of vehicle time later it is within 2 cm.
    rig.wait(lambda: rig.t_vehicle_s > t_rest + 6.0, 10, "5 s at rest")
    rig.pump(0.3)
    x2, y2 = truth.axis(t_rest + 5.0, t_rest + 6.0)
    assert math.hypot(x2 - x1, y2 - y1) < 0.02, (what, x1, y1, x2, y2)
    return math.hypot(x1 - x0, y1 - y0), t_rest - t_fault


@pytest.mark.parametrize("terrain", ["flat", "slope"])
def test_a_fault_mid_roll_stops_the_pair_within_a_bound(tmp_path: Path, terrain: str) -> None:
    sitl_args = ["--terrain", terrain, "--slope-deg", "3"] if terrain == "slope" else []
    # Real time while no companion answers (after the kill), as a vehicle would be.
    rig = PairRig(tmp_path, sitl_args=["--speed", "1", *sitl_args], watch_sitl_gcs=True)
    truth = Truth(rig)
    try:
        rig.wait_ready()
        rig.dock()
        # Roll toward -x_P: with the base heading north that is downhill on the slope.
        rig.roll(-50.0, RATE)
        t0 = rig.t_vehicle_s
        rig.wait(lambda: rig.t_vehicle_s > t0 + 2.5, 10, "cruise")

        # 1. The companion SIGKILLed: the vehicles brake the pair themselves.
        t_kill = rig.t_vehicle_s
        rig.kill_companion()
        kill_m, kill_s = _stop(rig, truth, t_kill, "the companion's kill")
        rotors = dict(truth.rotors)

        # 2. A new companion adopts the pair; roll again and lose the leading IMU.
        rig.start_companion()
        rig.wait(lambda: rig.config() == PairConfig.DOCKED, 30, "the new companion DOCKED")
        rig.wait(lambda: (1, "BATTERY_STATUS") in rig.last and (2, "BATTERY_STATUS") in rig.last, 5,
                 "both batteries through the new companion")  # fmt: skip
        rig.pump(0.5)
        rig.roll(-50.0, RATE)
        t0 = rig.t_vehicle_s
        rig.wait(lambda: rig.t_vehicle_s > t0 + 2.5, 10, "cruise again")
        n = len(rig.texts)
        t_loss = rig.t_vehicle_s
        rig.command(1, 1, d.MAV_CMD_SET_MESSAGE_INTERVAL, d.MAVLINK_MSG_ID_HIGHRES_IMU, -1)
        rig.wait(lambda: rig.said(COMPANION, "braking to rest on Cobot 2's IMU", n), 5, "the brake")
        imu_m, imu_s = _stop(rig, truth, t_loss, "the leading IMU's loss")
        said = [t for s, t, _ in rig.texts[n:] if s == COMPANION and t.startswith("safety stop")]
        print(
            f"{terrain}: companion killed at {RATE} rad/s: stopped in {kill_m:.3f} m, {kill_s:.2f} s "
            f"(rotors then {rotors}); leading IMU lost: {imu_m:.3f} m, {imu_s:.2f} s; {said}"
        )
        assert kill_m < STOP_BOUND_M
        assert imu_m < STOP_BOUND_M
        assert said[0].startswith("safety stop: IMU of leading Cobot 1 stale: missing for")
        if terrain == "flat":
            assert max(rotors.values()) < 1.0  # at rest on flat ground the vehicles' rotors stop
            assert any("at rest" in t and t.endswith("zero torque to both") for t in said)
        else:
            assert any("the pair rolls without torque" in t for t in said)
    finally:
        rig.close()
