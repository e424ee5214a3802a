"""One vehicle tick of every Cobot in one compiled call: commander, cascade or direct motor
commands, and the rotor command written into the world's state.

``vehicle_tick`` is ``Vehicle.control`` (vehicle.py) for all rows at once: the checks that need the
Python vehicle (direct motor control to be released on disarming, a motor-command timeout to
announce), then ``commander_tick``, then ``finish`` (the cascade, or the direct speeds with the gyro
filter running, and the clamped command in ``S[i, C0:C0+4]``, as ``World.set_rotor_speed_cmd``).
A row whose tick needs Python gets ``T_PYTHON`` = 1 and is left as it was; the vehicle runs its
Python tick for it and then ``finish`` on its own row.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from sitl_models.physics import layout as P  # noqa: N812

from . import layout as L  # noqa: N812
from .jit import jit
from .jit_cascade import control_step, gyro_lowpass, reset_state
from .jit_commander import commander_tick

Arr = NDArray[np.float64]


@jit
def finish(r: Arr, k: Arr, S: Arr, i: int, dt_s: float, reset: bool) -> int:
    """The rest of the tick once the setpoint is in the row, for Cobot ``i`` of the world; returns 1
    if a command was not finite (it is sent as 0).

    ``reset``: clear the cascade's integrators first (arming changed this tick); they are also
    cleared while landed and not engaged, as ``Vehicle.control`` does."""
    armed = r[L.C_ARMED] != 0.0
    if reset or (r[L.C_LANDED] != 0.0 and r[L.C_ENGAGED] == 0.0):
        reset_state(r)
    if r[L.M_ACTIVE] != 0.0 and armed:
        for j in range(4):
            r[L.O_N + j] = r[L.M_N + j]
        for c in range(L.O_THRUST, L.O_THRUST_SP + 1):
            r[c] = 0.0
        gyro_lowpass(r, k, dt_s)
        reset_state(r)
    else:
        if not armed:
            r[L.SP_KIND] = L.SP_STOP
        control_step(r, k, dt_s)
    r[L.C_LAST_THRUST] = r[L.O_THRUST_SP]
    lo, hi = k[L.K_N_MIN], k[L.K_N_MAX]
    bad = 0
    for j in range(4):
        n = r[L.O_N + j]
        if not math.isfinite(n):
            n = 0.0
            bad = 1
        S[i, P.C0 + j] = lo if n < lo else hi if n > hi else n
    return bad


@jit
def needs_python(r: Arr, k: Arr) -> bool:
    """Vehicle.control's own events: rotors to hand back on disarming, a motor-command timeout,
    the dock brake running (its law is Python's)."""
    if r[L.M_BRAKE] != 0.0:
        return True
    active = r[L.M_ACTIVE] != 0.0
    if active and r[L.C_ARMED] == 0.0:
        return True
    return bool(active and r[L.M_STOPPED] == 0.0 and r[L.S_T] - r[L.M_LAST_T] > k[L.K_MOTOR_TO])


@jit
def vehicle_tick(V: Arr, K: Arr, S: Arr, dt_s: float) -> int:
    """Tick every row; returns the number of non-finite rotor commands (counted by the world)."""
    bad = 0
    for i in range(V.shape[0]):
        r = V[i]
        k = K[i]
        if needs_python(r, k) or not commander_tick(r, k, dt_s):
            r[L.T_PYTHON] = 1.0
            continue
        r[L.T_PYTHON] = 0.0
        bad += finish(r, k, S, int(k[L.K_INDEX]), dt_s, False)
    return bad
