"""The paper's allocation: reproduces tau with zero thrust, refuses NaN/inf, saturates keeping direction."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from companion.airframe import geometry
from companion.airframe.loader import load_airframe
from companion.control.allocation import (
    AllocationError,
    PairAllocation,
    allocate,
    allocation_matrix,
    pair_forces,
    split_to_rotors,
    wrench_from_pair_forces,
)
from mavlink_dialect import pair_frames

CFG = load_airframe("titan")
ALLOC = PairAllocation.from_config(CFG)
torque = st.floats(min_value=-50.0, max_value=50.0, allow_nan=False, allow_infinity=False)


def _pair_wrench_from_rotors(n_top: tuple[float, ...], n_base: tuple[float, ...]) -> tuple[float, ...]:
    """Independent check through the SITL's geometry: sum of rotor forces/torques in P."""
    kt = ALLOC.k_t_N_s2_rad2
    rotors = geometry.pair_rotors_P(CFG.cobot, CFG.pair.height_rotor_to_rotor_m)
    f_by_paper_rotor = [0.0] * 8
    for k in range(4):
        f_by_paper_rotor[k] = kt * n_top[pair_frames.PAIR_TO_TOP_PX4[k]] ** 2
        f_by_paper_rotor[k + 4] = kt * n_base[pair_frames.PAIR_TO_BASE_PX4[k]] ** 2
    fz = 0.0
    tau = [0.0, 0.0, 0.0]
    for rotor, f in zip(rotors, f_by_paper_rotor, strict=True):
        fx, fy, fzi = (a * f for a in rotor.thrust_axis)
        x, y, z = rotor.position_m
        tau[0] += y * fzi - z * fy
        tau[1] += z * fx - x * fzi
        tau[2] += x * fy - y * fx + rotor.reaction_axis[2] * CFG.cobot.torque_to_thrust_m * f
        fz += fzi
    return (fz, *tau)


def test_matrix_is_the_papers() -> None:
    c, k = CFG.cobot.arm_length_m / math.sqrt(2.0), CFG.cobot.torque_to_thrust_m
    assert allocation_matrix(ALLOC) == ((1, 1, 1, 1), (-c, c, c, -c), (-c, -c, c, c), (-k, k, -k, k))


@settings(max_examples=400, deadline=None)
@given(torque, torque, torque, torque)
def test_forces_reproduce_tau_and_thrust(tx: float, ty: float, tz: float, fc: float) -> None:
    f = pair_forces(ALLOC, (tx, ty, tz), fc)
    f_cmd, tau = wrench_from_pair_forces(ALLOC, f)
    assert abs(f_cmd - fc) <= 1e-9
    for got, want in zip(tau, (tx, ty, tz), strict=True):
        assert abs(got - want) <= 1e-9


@settings(max_examples=300, deadline=None)
@given(torque, torque, torque)
def test_allocate_rotor_speeds_make_the_torque_with_zero_thrust(tx: float, ty: float, tz: float) -> None:
    cmd = allocate(ALLOC, (tx, ty, tz))
    fz, *tau = _pair_wrench_from_rotors(cmd.n_top_px4_rad_s, cmd.n_base_px4_rad_s)
    assert abs(fz) <= 1e-9
    for got, want in zip(tau, cmd.tau_applied_P_Nm, strict=True):
        assert abs(got - want) <= 1e-9
    # One rotor per pair spins, the other is stopped.
    for k in range(4):
        t = cmd.n_top_px4_rad_s[pair_frames.PAIR_TO_TOP_PX4[k]]
        b = cmd.n_base_px4_rad_s[pair_frames.PAIR_TO_BASE_PX4[k]]
        assert t == 0.0 or b == 0.0
        assert t >= 0.0
        assert b >= 0.0


@settings(max_examples=300, deadline=None)
@given(torque, torque, torque)
def test_saturation_keeps_direction_and_limits(tx: float, ty: float, tz: float) -> None:
    want = (tx, ty, tz)
    cmd = allocate(ALLOC, want)
    assert max(abs(f) for f in cmd.f_pair_N) <= ALLOC.f_max_rotor_N * (1 + 1e-12)
    n_max = math.sqrt(ALLOC.f_max_rotor_N / ALLOC.k_t_N_s2_rad2)
    assert max(cmd.n_top_px4_rad_s + cmd.n_base_px4_rad_s) <= n_max * (1 + 1e-12)
    norm = math.sqrt(sum(x * x for x in want))
    if norm > 1e-6:
        got = cmd.tau_applied_P_Nm
        gnorm = math.sqrt(sum(x * x for x in got))
        cos = sum(a * b for a, b in zip(want, got, strict=True)) / (norm * gnorm)
        assert cos > 1 - 1e-12
        assert 0.0 < cmd.scale <= 1.0
        assert gnorm <= norm * (1 + 1e-12)


def test_saturation_engages_for_a_large_roll_torque() -> None:
    big = (0.0, 10.0, 0.0)
    cmd = allocate(ALLOC, big)
    assert cmd.scale < 1.0
    assert cmd.tau_applied_P_Nm[1] == pytest.approx(4 * ALLOC.c_m * ALLOC.f_max_rotor_N)
    assert cmd.tau_applied_P_Nm[0] == 0.0
    small = allocate(ALLOC, (0.0, 0.1, 0.0))
    assert small.scale == 1.0
    assert small.tau_applied_P_Nm == (0.0, 0.1, 0.0)


def test_positive_roll_torque_spins_rear_top_and_front_base() -> None:
    """tau_y > 0: f_C, f_D > 0 (x < 0, top rotors 3,4) and f_A, f_B < 0 (base rotors 5,6)."""
    cmd = allocate(ALLOC, (0.0, 0.2, 0.0))
    fa, fb, fc, fd = cmd.f_pair_N
    assert (fa < 0, fb < 0, fc > 0, fd > 0) == (True, True, True, True)
    top, base = split_to_rotors(ALLOC, cmd.f_pair_N)
    assert top[pair_frames.PAIR_TO_TOP_PX4[2]] > 0
    assert top[pair_frames.PAIR_TO_TOP_PX4[0]] == 0
    assert base[pair_frames.PAIR_TO_BASE_PX4[0]] > 0
    assert base[pair_frames.PAIR_TO_BASE_PX4[2]] == 0


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_nan_and_inf_are_refused(bad: float) -> None:
    with pytest.raises(AllocationError, match="finite"):
        allocate(ALLOC, (0.0, bad, 0.0))
    with pytest.raises(AllocationError, match="finite"):
        pair_forces(ALLOC, (0.0, 0.0, 0.0), bad)


def test_bad_constants_are_refused() -> None:
    with pytest.raises(AllocationError, match="k_tau_m"):
        PairAllocation(c_m=0.08, k_tau_m=0.0, k_t_N_s2_rad2=1e-5, f_max_rotor_N=8.0)
