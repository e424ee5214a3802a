"""The rolling safety stop: faults judged on missing samples, and the brake to rest.

* ``PairWatch`` (pure): a stall of both streams is no fault, a lost stream is (in the other
  stream's time), loss is counted in a window, silence on the companion's clock is the backstop.
* Through real UDP (the in-process rig, a wheel driven by the commanded torque): the leading
  IMU lost mid-roll brakes the pair on the other Cobot's IMU; on a slope the pair, at rest with
  zero torque, rolls away and is braked again and held.
"""

from __future__ import annotations

import random

import pytest
from docked_wheel import L_M, Wheel, docked_rig  # noqa: F401 (the rig fixture)
from test_companion_app import Rig, state

from companion.control.safety import PairWatch, WatchdogLimits
from companion.pair.safety_stop import Phase
from companion.pair.state import PairConfig
from mavlink_dialect.generated import shapeshifter as d


def _feed(w: PairWatch, k: int, now_s: float, who: tuple[int, ...] = (0, 1)) -> None:
    for i in who:
        w.on_message(i, now_s)
        w.on_imu(i, 1_000_000 + 4000 * k, now_s)


def test_a_stall_of_both_streams_is_no_fault_a_lost_one_is() -> None:
    w = PairWatch(WatchdogLimits(), (1, 2))
    for k in range(100):
        _feed(w, k, 0.004 * k)
    # Both stall 0.8 s (the producer descheduled), then go on where they were: nothing missing.
    assert w.fault(0.4 + 0.8, 0) is None
    for k in range(100, 200):
        _feed(w, k, 1.2 + 0.004 * (k - 100))
        assert w.fault(1.2 + 0.004 * (k - 100), 0) is None
    # The leading IMU goes missing while Cobot 2's goes on: a fault after 0.2 s of Cobot 2's time.
    faults = []
    for k in range(200, 300):
        now = 1.6 + 0.004 * (k - 200)
        _feed(w, k, now, who=(1,))
        w.on_message(0, now)  # its link still carries other messages
        faults.append(w.fault(now, 0))
    first = next(i for i, f in enumerate(faults) if f is not None)
    assert 48 <= first <= 51  # 50 of its samples (the first counts the one after the last leading)
    assert faults[first] is not None
    assert faults[first].startswith("safety stop: IMU of leading Cobot 1 stale: missing for 0.20")
    assert "of Cobot 2's time" in faults[first]
    assert w.reachable(1, 2.0)
    assert not w.reachable(0, 2.0)


def test_a_stream_back_from_an_outage_does_not_blame_the_other() -> None:
    w = PairWatch(WatchdogLimits(), (1, 2))
    for k in range(50):
        _feed(w, k, 0.004 * k)
    for k in range(50, 150):  # Cobot 2 is out for 0.4 s: the link fault is its
        _feed(w, k, 0.004 * k, who=(0,))
    assert w.fault(0.6, 0) is not None
    assert "link to Cobot 2 quiet" in str(w.fault(0.6, 0))
    _feed(w, 150, 0.6)  # it is back, its clock 0.4 s further on: that is not Cobot 1's silence
    assert w.fault(0.6, 0) is None


def test_loss_is_counted_in_a_window_and_a_lossy_link_is_not_a_lost_one() -> None:
    rng = random.Random(7)
    for loss, faulted in ((0.1, False), (0.3, False), (0.65, True)):
        w = PairWatch(WatchdogLimits(), (1, 2))
        seen = []
        for k in range(2500):  # 10 s at 250 Hz
            now = 0.004 * k
            _feed(w, k, now, who=(1,))
            if k < 10 or rng.random() >= loss:
                _feed(w, k, now, who=(0,))
            seen.append(w.fault(now, 0))
        bad = [f for f in seen if f is not None]
        assert bool(bad) == faulted, (loss, bad[:1])
        if faulted:
            assert "samples missing in 0.50 s (limit 50%)" in bad[0]
        assert w.missing_samples[0] == pytest.approx(loss * 2490, rel=0.1)


def test_silence_on_the_companion_clock_is_the_backstop() -> None:
    w = PairWatch(WatchdogLimits(silence_s=1.0), (1, 2))  # the default is 2 s
    for k in range(50):
        _feed(w, k, 0.004 * k)
    assert w.fault(1.1, 0) is None
    assert str(w.fault(1.3, 0)).startswith("safety stop: link to Cobot 1 quiet for 1.10 s (limit 1.00)")


# ----------------------------------------------------------------------------- through UDP


def test_the_leading_imu_lost_mid_roll_brakes_on_the_other_cobots(rig: Rig) -> None:
    wheel = Wheel(rig)
    wheel.step(250, setpoint=1.0)
    assert state(rig) == PairConfig.ROLLING
    omega0 = rig.omega_y
    assert omega0 == pytest.approx(1.0, abs=0.05)
    at_loss = wheel.travelled_m
    wheel.step(400, setpoint=1.0, imu=(1,))  # Cobot 1 (leading IMU) goes on with its link, without its IMU
    pair = rig.companion.pair
    assert state(rig) == PairConfig.DOCKED
    assert pair.safety_stop
    assert abs(rig.omega_y) < 0.05
    stop = next(t for t in wheel.said if t.startswith("safety stop: IMU of leading Cobot 1 stale"))
    assert stop.endswith("braking to rest on Cobot 2's IMU")
    assert any(t.startswith("safety stop: the pair is at rest") for t in wheel.said)
    # 0.2 s of detection at 1 rad/s, then the 3 rad/s^2 ramp's omega^2 l / (2 a), and the PI's lag.
    stopping_m = wheel.travelled_m - at_loss
    assert stopping_m < omega0 * L_M * 0.2 + omega0**2 * L_M / 6.0 + 0.02
    for cmd in (v.of_type("SHAPESHIFTER_MOTOR_COMMAND")[-1] for v in rig.v):
        assert cmd.flags & d.SHAPESHIFTER_MOTOR_FLAG_ZERO_TORQUE
    print(f"leading IMU lost at {omega0:.2f} rad/s: stopped in {stopping_m:.3f} m")


def test_on_a_slope_the_pair_rolling_away_without_torque_is_braked_again_and_held(rig: Rig) -> None:
    """A slope of 3 deg pulls with m g l sin(3 deg) = 0.023 N m; the rig's wheel has no rolling
    resistance, so with zero torque it rolls away: braked again, it is held at rest."""
    wheel = Wheel(rig, slope_torque_Nm=-0.0226)
    wheel.step(250, setpoint=1.0)
    assert state(rig) == PairConfig.ROLLING
    at_loss = wheel.travelled_m
    wheel.step(250, setpoint=None, imu=(0,), links=(0,))  # Cobot 2's link falls silent
    pair = rig.companion.pair
    assert pair.safety_stop
    wheel.step(750, setpoint=None, imu=(0,), links=(0,))
    assert pair.safety.phase is Phase.HOLDING
    assert any(
        "the pair rolls without torque" in t and "holding it at rest on Cobot 1's IMU" in t
        for t in wheel.said
    )
    held_at = wheel.travelled_m
    wheel.step(1000, setpoint=None, imu=(0,), links=(0,))  # 4 s more: it stays where it is
    assert abs(wheel.travelled_m - held_at) < 0.005
    assert abs(rig.omega_y) < 0.01
    print(f"3 deg: stopped within {wheel.travelled_m - at_loss:.3f} m, then held")


def test_the_timeouts_follow_a_late_link_but_not_an_outage() -> None:
    lim = WatchdogLimits()
    w = PairWatch(lim, (1, 2))
    k = 0

    def run(n: int, lead_late_by: int = 0) -> list[str | None]:
        """n samples of Cobot 2; Cobot 1's arrive ``lead_late_by`` samples late, all of them."""
        nonlocal k
        faults = []
        for j in range(n):
            now = 0.004 * (k + j)
            _feed(w, k + j, now, who=(1,))
            if j >= lead_late_by:  # the late ones arrive in a burst, then it keeps up
                for late in range(k + (j - lead_late_by if j > lead_late_by else 0), k + j + 1):
                    w.on_message(0, now)
                    w.on_imu(0, 1_000_000 + 4000 * late, now)
            faults.append(w.fault(now, 0))
        k += n
        return faults

    run(100)
    assert w.timeout_s(0, 0.4, lim.imu_timeout_s) == pytest.approx(0.2)
    # Late by 0.3 s (75 samples) on a clean link: a fault at 0.2 s (an outage would look the same).
    assert any(f is not None for f in run(200, lead_late_by=75))
    # It came back with nothing missing: late, not lost. The timeout now follows it...
    assert w.timeout_s(0, 0.004 * k, lim.imu_timeout_s) > 0.4
    # ...so the next lateness like it is not a fault.
    assert all(f is None for f in run(200, lead_late_by=75))
    # An outage (back with 0.5 s of samples missing) does not raise it further; a minute later
    # the memory of the lateness has decayed toward the base.
    before = w.timeout_s(0, 0.004 * k, lim.imu_timeout_s)
    k += 125
    run(10)
    assert w.timeout_s(0, 0.004 * k, lim.imu_timeout_s) <= before
    assert w.timeout_s(0, 0.004 * k + 120.0, lim.imu_timeout_s) < 0.2 + 0.1
