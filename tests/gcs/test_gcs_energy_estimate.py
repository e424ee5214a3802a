"""The live view's energy estimate is the analytic model (sitl_models.energy), not the vehicle's
own integration: a scripted mission (fly across a 2 deg slope, rest on the ground, roll the docked
pair up it) goes through the recorder as MAVLink frames, the .rrd is read back, and the model's
power and energy are checked against sitl_models.energy evaluated here, and against the measured
energy (which they must not copy)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from companion.airframe import load_airframe
from gcs.app import GcsOptions, new_recorder
from gcs.fleet.energy_estimate import MIN_STEP_S
from gcs.link.decode import FrameDecoder
from gcs.viz.readback import read_recording
from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import new_codec
from sitl_models.energy.model import build_model, fly_power_W, roll_power_W, static_resistance_N

CFG = load_airframe("titan")
MODEL = build_model(CFG)
SLOPE_DEG = 2.0  # terrain "slope": uphill to the north
RATE_HZ = 50.0
MEASURED_W = 5.0  # what the scripted vehicles report (SHAPESHIFTER_ENERGY_STATUS)
ROLLING = mavlink.SHAPESHIFTER_CONFIG_ROLLING
SINGLE = mavlink.SHAPESHIFTER_CONFIG_SINGLE_FLIGHT
PHASES = (  # (name, start, end) in vehicle s
    ("fly", 1.0, 5.0),
    ("ground", 5.0, 7.0),
    ("roll", 7.0, 12.0),
)
ARMED = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mavlink.MAV_MODE_FLAG_SAFETY_ARMED


def _velocity(phase: str, sysid: int) -> tuple[float, float]:
    if phase == "fly":
        return (0.0, 1.0)  # east: across the slope, 0 deg along the track
    if phase == "roll":
        # Each Cobot's centre of mass circles the axis: +-0.2 m/s sideways, the axis goes 0.5 north.
        return (0.5, 0.2 if sysid == 1 else -0.2)
    return (0.0, 0.0)


def _frames(t: float, phase: str, k: int) -> list[bytes]:
    out: list[bytes] = []
    ms, us = round(t * 1000), round(t * 1e6)
    for sysid in (1, 2):
        c: Any = new_codec(sysid, 1)
        vn, ve = _velocity(phase, sysid)
        x, y = vn * t, ve * t + 2.0 * sysid
        z = -3.0 if phase == "fly" else -math.tan(math.radians(SLOPE_DEG)) * x
        if k % 10 == 0:
            flying = phase == "fly"
            out.append(c.heartbeat_encode(2, 12, ARMED if flying else 0, 0, 4).pack(c))
            landed = mavlink.MAV_LANDED_STATE_IN_AIR if flying else mavlink.MAV_LANDED_STATE_ON_GROUND
            out.append(c.extended_sys_state_encode(0, landed).pack(c))
            docked = int(phase == "roll")
            pems = [docked] * 2
            dock = c.shapeshifter_dock_status_encode(us, pems, pems, [0.0] * 2, 3 - sysid, docked, 0)
            out.append(dock.pack(c))
        out.append(c.local_position_ned_encode(ms, x, y, z, vn, ve, 0.0).pack(c))
        if k % 5 == 0:
            e_hJ = (100.0 + MEASURED_W * t) / 100.0
            out.append(c.shapeshifter_energy_status_encode(us, MEASURED_W, e_hJ, 800.0, 1e4, 1e3).pack(c))
    if k % 25 == 0:
        comp: Any = new_codec(191, 191)
        config = ROLLING if phase == "roll" else SINGLE
        out.append(comp.shapeshifter_configuration_encode(us, config, 1, 2, 1, 3, 0, 0.0).pack(comp))
    return out


@pytest.fixture(scope="module")
def rrd(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("energy") / "estimate.rrd"
    recorder = new_recorder(CFG, GcsOptions(save_rrd=path, terrain="slope", slope_deg=SLOPE_DEG))
    decoder = FrameDecoder()
    k = 0
    for phase, t0, t1 in PHASES:
        for i in range(round((t1 - t0) * RATE_HZ)):
            t = t0 + i / RATE_HZ
            for frame in _frames(t, phase, k):
                for msg in decoder.decode(frame):
                    recorder.handle(msg, 1.7e9 + t)
            recorder.tick(1.7e9 + t)
            k += 1
    recorder.flush()
    recorder.rec.flush(timeout_sec=30)
    recorder.rec.disconnect()
    assert decoder.counters.rejected == 0
    return path


def _expected_W(phase: str) -> float:
    if phase == "fly":
        return float(fly_power_W(MODEL, 1.0, 0.0))
    if phase == "roll":
        f_static = static_resistance_N(MODEL, math.radians(SLOPE_DEG), CFG.pair.rolling_resistance)
        return 0.5 * float(roll_power_W(MODEL, 0.5, f_static))  # half the pair's, at the axis' speed
    return 0.0


def _phase_of(t: float) -> str:
    return next(name for name, t0, t1 in PHASES if t0 <= t < t1)


@pytest.mark.parametrize("sysid", [1, 2])
def test_model_power_is_the_analytic_model_for_each_mode(rrd: Path, sysid: int) -> None:
    rec = read_recording(rrd)
    power = rec.series(f"/cobot/{sysid}/model_power_W", "Scalars:scalars")
    t, p = np.asarray(power.t_vehicle_s), power.array()[:, 0]
    assert len(t) > 40  # every MIN_STEP_S of vehicle time (or the next position sample after it)
    assert np.all(np.diff(t) >= MIN_STEP_S - 1e-9)
    assert np.all(np.diff(t) < MIN_STEP_S + 1.5 / RATE_HZ)
    seen = set()
    for ti, pi in zip(t, p, strict=True):
        phase = _phase_of(ti)
        if any(abs(ti - t0) < 0.25 for _, t0, _ in PHASES[1:]):
            continue  # the configuration and landed state arrive at their own rates
        seen.add(phase)
        assert pi == pytest.approx(_expected_W(phase), rel=1e-9, abs=1e-12), (ti, phase)
    assert seen == {"fly", "ground", "roll"}
    assert _expected_W("fly") > 3.0 > _expected_W("roll") > 0.0


@pytest.mark.parametrize("sysid", [1, 2])
def test_model_energy_integrates_the_model_not_the_measurement(rrd: Path, sysid: int) -> None:
    rec = read_recording(rrd)
    model = rec.series(f"/cobot/{sysid}/energy/model_J", "Scalars:scalars")
    power = rec.series(f"/cobot/{sysid}/model_power_W", "Scalars:scalars")
    measured = rec.series(f"/cobot/{sysid}/energy/measured_J", "Scalars:scalars")
    t, e = np.asarray(model.t_vehicle_s), model.array()[:, 0]
    p = power.array()[:, 0]
    assert list(t) == list(power.t_vehicle_s)
    # Starts where the measurement stood at the first sample (its last report, at most 0.1 s old),
    # then the trapezoid of the model's power.
    assert e[0] == pytest.approx(100.0 + MEASURED_W * t[0], abs=MEASURED_W * 0.1)
    trapezoid = 0.5 * (p[1:] + p[:-1]) * np.diff(t)
    assert np.allclose(np.diff(e), trapezoid, rtol=1e-9, atol=1e-8)  # time stamps in ns
    # Over the whole script: the analytic piecewise integral (boundaries smear by < one step each).
    exact = sum(_expected_W(name) * (min(t1, t[-1]) - max(t0, t[0])) for name, t0, t1 in PHASES)
    step = MIN_STEP_S + 0.25
    assert e[-1] - e[0] == pytest.approx(exact, abs=2 * step * _expected_W("fly"))
    # The measurement grew at 5 W all along: the two lines are not the same line.
    m = measured.array()[:, 0]
    assert m[-1] - m[0] == pytest.approx(MEASURED_W * (measured.t_vehicle_s[-1] - measured.t_vehicle_s[0]))
    assert abs((e[-1] - e[0]) - (m[-1] - m[0])) > 10.0
