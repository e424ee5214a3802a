"""Roll commands: distance integration, braking lead, setpoint timeout, refused inputs."""

from __future__ import annotations

import math

import pytest

from companion.control.roll_supervisor import RollLimits, RollSupervisor

L = 0.2


def test_distance_integrates_omega_l_dt() -> None:
    r = RollSupervisor(L, RollLimits())
    for _ in range(250):
        r.integrate(1.5, 0.004)
    assert r.distance_m == pytest.approx(1.5 * L * 1.0)
    assert r.angle_rad == pytest.approx(1.5)


def test_rate_is_ramped_with_its_acceleration() -> None:
    r = RollSupervisor(L, RollLimits(accel_rad_s2=2.0))
    r.set_rate((0.0, 1.0, 0.0), 0.0)
    assert r.update(0.0, 0.0) == (0.0, 0.0, 0.0)
    assert r.update(0.1, 0.0)[1] == pytest.approx(0.2)
    assert r.alpha_cmd_y_rad_s2 == pytest.approx(2.0)
    for k in range(2, 11):
        r.update(0.1 * k, 0.0)
    assert r.omega_cmd[1] == pytest.approx(1.0)
    assert r.update(0.95, 0.0)[1] == pytest.approx(1.0)
    assert r.alpha_cmd_y_rad_s2 == 0.0


def test_roll_distance_brakes_on_the_ramp_and_stops_on_the_goal() -> None:
    """A perfect tracker (omega = ramped command) ends within one step of the goal."""
    r = RollSupervisor(L, RollLimits(accel_rad_s2=3.0))
    assert r.roll_distance(-2.0, 1.0, 0.0) is None
    assert r.omega_target == (0.0, -1.0, 0.0)
    t, w = 0.0, 0.0
    while not r.at_rest(t, w):
        w = r.update(t, w)[1]
        r.integrate(w, 0.004)
        t += 0.004
        assert t < 20.0
    assert r.distance_m == pytest.approx(-2.0, abs=0.002)
    assert r.omega_cmd == (0.0, 0.0, 0.0)
    assert r.last_result.startswith("roll done: -2.00 m goal")
    assert r.stopping_distance_m(1.0) == pytest.approx(L / 6.0)


def test_setpoint_holds_then_times_out() -> None:
    r = RollSupervisor(L, RollLimits(setpoint_timeout_s=1.0, accel_rad_s2=10.0))
    assert r.set_rate((0.0, 2.0, 0.0), 10.0) is None
    for k in range(19):
        r.update(10.0 + 0.05 * k, 0.0)
    assert r.update(10.95, 2.0) == (0.0, 2.0, 0.0)
    r.update(11.1, 2.0)
    assert r.mode == "stopping"
    assert r.omega_target == (0.0, 0.0, 0.0)
    assert "no ROLL_SETPOINT" in r.last_result
    assert r.timed_out  # a stop nobody asked for: the companion latches it
    assert not r.at_rest(11.2, 0.01)  # still ramping down
    r.update(11.4, 0.0)
    assert r.at_rest(11.4, 0.01) is False
    assert r.at_rest(11.8, 0.01)


@pytest.mark.parametrize(
    ("distance", "rate", "words"),
    [
        (math.nan, 1.0, "finite"),
        (5.0, math.inf, "finite"),
        (0.0, 1.0, "non-zero"),
        (5.0, 0.0, "rate > 0"),
        (5.0, 9.0, "above"),
    ],
)
def test_bad_roll_distance(distance: float, rate: float, words: str) -> None:
    r = RollSupervisor(L, RollLimits(max_rate_rad_s=4.0))
    bad = r.roll_distance(distance, rate, 0.0)
    assert bad is not None
    assert words in bad
    assert r.mode == "idle"


def test_bad_setpoints() -> None:
    r = RollSupervisor(L, RollLimits(max_rate_rad_s=4.0))
    bad = r.set_rate((0.0, math.nan, 0.0), 0.0)
    assert bad is not None
    assert "not finite" in bad
    bad = r.set_rate((0.0, 5.0, 0.0), 0.0)
    assert bad is not None
    assert "above" in bad
    assert r.mode == "idle"


def test_a_zero_setpoint_that_times_out_is_not_an_unasked_stop() -> None:
    r = RollSupervisor(L, RollLimits(setpoint_timeout_s=1.0))
    r.set_rate((0.0, 0.0, 0.0), 0.0)
    r.update(0.5, 0.0)
    r.update(1.1, 0.0)
    assert r.mode == "stopping"
    assert not r.timed_out
    r.set_rate((0.0, 1.0, 0.0), 2.0)  # a new setpoint, or a distance, clears it
    r.update(3.1, 1.0)
    assert r.timed_out
    assert r.roll_distance(1.0, 1.0, 3.2) is None
    assert not r.timed_out
