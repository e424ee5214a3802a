"""Body-rate loop in the manner of PX4's mc_rate_control (RateControl.cpp), in physical units.

    e = omega_sp - omega
    alpha_cmd = K_p e + K_i int(e) - K_d d(omega)/dt + K_ff omega_sp     [rad/s^2]
    tau_cmd_B = J alpha_cmd + omega x (J omega)                         [N m]

PX4 outputs a normalised torque and leaves the scaling to the mixer; here the gains are angular
accelerations per rate error and the output is a torque in N m, so the same gains fit any Cobot
inertia and any world (the mixer then turns N m into rotor speeds with this Cobot's geometry).
Anti-windup as PX4: the integrator does not grow in an axis the mixer reports saturated, its
growth fades for large errors (i factor 1 - (e / 400 deg/s)^2), and it is clamped.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .quat import Vec3, cross

_I_FADE_RAD_S = math.radians(400.0)


@dataclass(frozen=True, slots=True)
class RateGains:
    """Per-axis (x, y, z) gains: P [1/s], I [1/s^2], D [-], FF [1/s], integrator limit [rad/s^2]."""

    p: Vec3 = (20.0, 20.0, 6.0)
    i: Vec3 = (10.0, 10.0, 4.0)
    d: Vec3 = (0.15, 0.15, 0.0)
    ff: Vec3 = (0.0, 0.0, 0.0)
    int_lim_rad_s2: Vec3 = (8.0, 8.0, 4.0)


@dataclass(frozen=True, slots=True)
class RateState:
    integral_rad_s2: Vec3 = (0.0, 0.0, 0.0)  # K_i * int(e), already scaled
    omega_prev_rad_s: Vec3 | None = None


def rate_step(
    gains: RateGains,
    state: RateState,
    inertia_kg_m2: Vec3,
    omega_sp_B_rad_s: Vec3,
    omega_B_rad_s: Vec3,
    dt_s: float,
    saturated_rp: bool = False,
    saturated_yaw: bool = False,
    landed: bool = False,
) -> tuple[RateState, Vec3]:
    """One rate-loop step; returns the new state and ``tau_cmd_B_Nm`` (FRD body torque)."""
    e = (
        omega_sp_B_rad_s[0] - omega_B_rad_s[0],
        omega_sp_B_rad_s[1] - omega_B_rad_s[1],
        omega_sp_B_rad_s[2] - omega_B_rad_s[2],
    )
    prev = state.omega_prev_rad_s if state.omega_prev_rad_s is not None else omega_B_rad_s
    inv_dt = 1.0 / dt_s if dt_s > 0.0 else 0.0
    sat = (saturated_rp, saturated_rp, saturated_yaw)
    integral = list(state.integral_rad_s2)
    if not landed and dt_s > 0.0:
        for k in range(3):
            if sat[k]:
                continue
            fade = max(0.0, 1.0 - (e[k] / _I_FADE_RAD_S) ** 2)
            lim = gains.int_lim_rad_s2[k]
            integral[k] = min(max(integral[k] + gains.i[k] * fade * e[k] * dt_s, -lim), lim)
    elif landed:
        integral = [0.0, 0.0, 0.0]
    alpha = tuple(
        gains.p[k] * e[k]
        + integral[k]
        - gains.d[k] * (omega_B_rad_s[k] - prev[k]) * inv_dt
        + gains.ff[k] * omega_sp_B_rad_s[k]
        for k in range(3)
    )
    jw = (
        inertia_kg_m2[0] * omega_B_rad_s[0],
        inertia_kg_m2[1] * omega_B_rad_s[1],
        inertia_kg_m2[2] * omega_B_rad_s[2],
    )
    gyro = cross(omega_B_rad_s, jw)
    tau = (
        inertia_kg_m2[0] * alpha[0] + gyro[0],
        inertia_kg_m2[1] * alpha[1] + gyro[1],
        inertia_kg_m2[2] * alpha[2] + gyro[2],
    )
    new_state = RateState(
        integral_rad_s2=(integral[0], integral[1], integral[2]), omega_prev_rad_s=omega_B_rad_s
    )
    return new_state, tau
