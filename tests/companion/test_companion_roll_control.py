"""PI on body rates with anti-windup, through the allocation."""

from __future__ import annotations

import math

import pytest

from companion.airframe.loader import load_airframe
from companion.control.allocation import PairAllocation
from companion.control.roll_control import RollGains, RollInputError, RollPIState, roll_step

CFG = load_airframe("titan")
ALLOC = PairAllocation.from_config(CFG)
GAINS = RollGains(kp_Nm_s_rad=(0.1, 0.5, 0.1), ki_Nm_rad=(0.2, 2.0, 0.2), integral_limit_Nm=(0.3, 1.5, 0.1))


def test_proportional_and_integral_terms() -> None:
    state = RollPIState()
    state, out = roll_step(GAINS, ALLOC, state, (0.0, 1.0, 0.0), (0.0, 0.4, 0.0), 0.004)
    assert out.error_P_rad_s == pytest.approx((0.0, 0.6, 0.0))
    assert state.integral_rad == pytest.approx((0.0, 0.6 * 0.004, 0.0))
    assert out.tau_cmd_P_Nm[1] == pytest.approx(0.5 * 0.6 + 2.0 * 0.6 * 0.004)
    assert out.rotors.tau_applied_P_Nm == pytest.approx(out.tau_cmd_P_Nm)
    # Integral accumulates while the error persists.
    for _ in range(9):
        state, out = roll_step(GAINS, ALLOC, state, (0.0, 1.0, 0.0), (0.0, 0.4, 0.0), 0.004)
    assert state.integral_rad[1] == pytest.approx(10 * 0.6 * 0.004)


def test_closed_loop_on_a_rigid_wheel_tracks_the_rate() -> None:
    """Simulated J omega' = tau - b omega about y: the PI removes the steady error."""
    j, b = 0.086, 0.02
    omega = 0.0
    state = RollPIState()
    for _ in range(2500):
        state, out = roll_step(GAINS, ALLOC, state, (0.0, 1.0, 0.0), (0.0, omega, 0.0), 0.004)
        omega += 0.004 * (out.rotors.tau_applied_P_Nm[1] - b * omega) / j
    assert omega == pytest.approx(1.0, abs=1e-3)


def test_anti_windup_bounds_the_integral_and_recovers_fast() -> None:
    """A stalled wheel (omega stuck at 0, output saturated) must not wind the integral up."""
    big = RollGains(
        kp_Nm_s_rad=(0.1, 5.0, 0.1), ki_Nm_rad=(0.2, 5.0, 0.2), integral_limit_Nm=(0.3, 100.0, 0.1)
    )
    state = RollPIState()
    for _ in range(2000):  # 8 s stalled with a 1 rad/s error: saturated from the first step
        state, out = roll_step(big, ALLOC, state, (0.0, 1.0, 0.0), (0.0, 0.0, 0.0), 0.004)
        assert out.rotors.scale < 1.0
    assert state.integral_rad[1] == pytest.approx(0.0)  # frozen: error and torque share a sign
    # Error reverses: torque reverses at once (no wound-up integral to unwind).
    state, out = roll_step(big, ALLOC, state, (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 0.004)
    assert out.rotors.tau_applied_P_Nm[1] < 0.0


def test_integral_limit_clamps() -> None:
    state = RollPIState()
    for _ in range(5000):
        state, _ = roll_step(GAINS, ALLOC, state, (0.0, 0.0, 0.05), (0.0, 0.0, 0.0), 0.01)
    assert GAINS.ki_Nm_rad[2] * state.integral_rad[2] == pytest.approx(GAINS.integral_limit_Nm[2])


def test_long_gap_is_capped() -> None:
    state, _ = roll_step(GAINS, ALLOC, RollPIState(), (0.0, 1.0, 0.0), (0.0, 0.0, 0.0), 10.0)
    assert state.integral_rad[1] == pytest.approx(0.05)


@pytest.mark.parametrize(
    ("des", "meas", "dt"),
    [
        ((0.0, math.nan, 0.0), (0.0, 0.0, 0.0), 0.004),
        ((0.0, 0.0, 0.0), (math.inf, 0.0, 0.0), 0.004),
        ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), math.nan),
        ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), -0.001),
    ],
)
def test_bad_inputs_are_refused(
    des: tuple[float, float, float], meas: tuple[float, float, float], dt: float
) -> None:
    with pytest.raises(RollInputError):
        roll_step(GAINS, ALLOC, RollPIState(), des, meas, dt)


def test_bad_gains_are_refused() -> None:
    with pytest.raises(RollInputError, match="kp"):
        RollGains(kp_Nm_s_rad=(0.1, -1.0, 0.1))


def test_feedforward_adds_to_the_pi_torque() -> None:
    _, pi_only = roll_step(GAINS, ALLOC, RollPIState(), (0.0, 0.5, 0.0), (0.0, 0.5, 0.0), 0.004)
    _, with_ff = roll_step(
        GAINS, ALLOC, RollPIState(), (0.0, 0.5, 0.0), (0.0, 0.5, 0.0), 0.004, (0.0, 0.25, 0.0)
    )
    assert pi_only.tau_cmd_P_Nm == (0.0, 0.0, 0.0)
    assert with_ff.tau_cmd_P_Nm == pytest.approx((0.0, 0.25, 0.0))
    with pytest.raises(RollInputError, match="tau_ff"):
        roll_step(GAINS, ALLOC, RollPIState(), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.004, (math.nan, 0, 0))
