"""Gyro bias learnt at rest: converges to the mean, refuses motion, is subtracted."""

from __future__ import annotations

import random

import pytest

from companion.control.gyro_bias import RestBias


def test_bias_converges_and_is_subtracted() -> None:
    rng = random.Random(1)
    b = RestBias()
    true = (0.004, -0.006, 0.002)
    for _ in range(1000):  # 4 s at 250 Hz
        b.rest_sample(tuple(x + rng.gauss(0.0, 0.003) for x in true), 0.004)  # type: ignore[arg-type]
    for got, want in zip(b.bias_P_rad_s, true, strict=True):
        assert got == pytest.approx(want, abs=0.0007)
    assert b.correct((1.0, 2.0, 3.0)) == pytest.approx(
        (1.0 - true[0], 2.0 - true[1], 3.0 - true[2]), abs=0.001
    )


def test_not_used_before_min_rest_and_motion_is_refused() -> None:
    b = RestBias(min_rest_s=1.0)
    for _ in range(200):  # 0.8 s
        b.rest_sample((0.01, 0.0, 0.0), 0.004)
    assert b.bias_P_rad_s == (0.0, 0.0, 0.0)
    b.interrupt()
    for _ in range(500):
        b.rest_sample((0.0, 0.2, 0.0), 0.004)  # turning: not a bias
    assert b.bias_P_rad_s == (0.0, 0.0, 0.0)
    assert b.refused > 0
