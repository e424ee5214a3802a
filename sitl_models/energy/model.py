"""Steady-state power of the rolling pair and of a flying Cobot (paper, "Framework for the energy
efficiency analysis"), vectorised over speed and terrain, on top of ``physics/power.py``.

Planar motion along a slope of angle ``theta`` (positive uphill), speed ``v > 0`` along it, still
air. Everything the paper leaves open is a field of ``EnergyOptions``; docs/energy_model.md derives
each default. All functions are pure and broadcast their array arguments (numpy rules).

Rolling (both Cobots docked, mass 2 m, radius l, no slip: omega = v / l). Pure torque about the
cylinder axis (the paper's M with f_cmd = 0) balances, at steady state,

    tau = (F_s + D) l,     F_s = 2 m g (sin theta + C_rr cos theta),   D = 1/2 C_d rho A v^2

(rolling resistance torque C_rr (r . n) l with r . n = 2 m g cos theta, gravity along the slope,
drag at the axis). M^-1 gives |f_A| = .. = |f_D| = |tau| / (4 c): four rotors, one of each
opposite pair, each of thrust f = |tau| / (4 c). A rotor at body offset (x_b, z_b) from the axis,
thrust axis n = +-z_b, seen at rotation angle phi, moves through the air with

    u = v x_slope + omega y x r(phi),    u . n = sigma omega c + v sin(phi),
    |u|^2 = v^2 + 2 v omega (sigma c sin(phi) + z_b cos(phi)) + omega^2 (c^2 + z_b^2)

(sigma = sign(tau), z_b = +h/2 for rotors 1-4 of companion/airframe/geometry.py; the sign of z_b
drops out of the mean over a revolution, as phi -> pi - phi maps one onto the other).
Its power is ``power.rotor_electrical_power_W`` with v_axial = u . n and v_edge the rest, averaged
over a revolution by the midpoint rule; the other active rotor class is the same one half a turn
later, so the pair draws 4 x that mean. The mean of f (nu + u . n) is tau omega + induced power:
the useful work appears through the rotors' own motion, with no separate term.

Flying (one Cobot at constant height above the slope): thrust T along the tilted disc axis balances
weight and drag, T sin a = D cos theta, T cos a = m g + D sin theta, with a the forward tilt from
the vertical (nose down); the disc sees v_axial = v sin(a + theta), v_edge = v cos(a + theta).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from companion.airframe.params import Airframe
from sitl_models.physics.power import rotor_electrical_power_W

Array = NDArray[np.float64]

_PITCH_SCAN_POINTS = 32
_PITCH_ILLINOIS_MAX = 40
_PITCH_TOL_RAD = 1e-14


class RollArea(StrEnum):
    """How the rolling pair's drag area A = (h|cos phi| + 2l|sin phi|) w is taken over a turn."""

    MEAN = "mean"  # its mean over a revolution, (2/pi)(h + 2l) w: one steady torque
    WORST = "worst"  # its maximum sqrt(h^2 + 4 l^2) w
    PER_ANGLE = "per_angle"  # A(phi) at each angle: torque and power follow it, power averaged


class RollInflow(StrEnum):
    """Which velocity through the air a rolling rotor's power is evaluated with."""

    KINEMATIC = "kinematic"  # translation plus rotation about the axis (each rotor's own velocity)
    TRANSLATION = "translation"  # the axis' velocity only (paper's nu_inf sin(alpha), alpha = phi)
    STATIC = "static"  # no inflow: hover power of the required thrust


class FlyAreaAngle(StrEnum):
    """Which angle enters the flying Cobot's A = (h|cos|+2l|sin|) w."""

    TO_VELOCITY = "to_velocity"  # angle between the base and the velocity, a + theta
    PITCH = "pitch"  # the pitch to the horizon, a (paper: "angle ... to the inertial frame")


class EnergySource(StrEnum):
    """Where one battery's energy comes from."""

    CAPACITY = "capacity"  # capacity x nominal voltage (Battery.energy_J: 87.12 kJ)
    PAPER = "paper"  # the paper's stated figure (Battery.paper_stated_energy_J: 870 kJ)


class ModelError(ValueError):
    """An option or input the energy model refuses; the message names it."""


@dataclass(frozen=True, slots=True)
class EnergyOptions:
    """The choices the paper leaves open (defaults derived in docs/energy_model.md)."""

    lever_arm_m: float | None = None  # rotor offset from the roll axis along x_P; None: c = a/sqrt(2)
    roll_area: RollArea = RollArea.MEAN
    roll_inflow: RollInflow = RollInflow.KINEMATIC
    fly_area_angle: FlyAreaAngle = FlyAreaAngle.TO_VELOCITY
    alpha_sign: float = 1.0  # +1: paper's alpha nose-up positive; -1 flips the flying disc inflow
    roll_batteries: int = 2  # batteries feeding the rolling pair (each Cobot drives its own rotors)
    fly_batteries: int = 1  # batteries feeding one flying Cobot
    energy_source: EnergySource = EnergySource.CAPACITY
    usable_fraction: float = 1.0  # share of a battery's energy that can be drawn
    phi_samples: int = 16  # midpoint-rule samples of a revolution (spectral: 16 -> 1e-9)

    def __post_init__(self) -> None:
        if self.lever_arm_m is not None and not (math.isfinite(self.lever_arm_m) and self.lever_arm_m > 0):
            raise ModelError(f"lever_arm_m must be > 0, got {self.lever_arm_m}")
        if self.alpha_sign not in (1.0, -1.0):
            raise ModelError(f"alpha_sign must be +1 or -1, got {self.alpha_sign}")
        if self.roll_batteries < 1 or self.fly_batteries < 1:
            raise ModelError("roll_batteries and fly_batteries must be >= 1")
        if not 0.0 < self.usable_fraction <= 1.0:
            raise ModelError(f"usable_fraction must be in (0, 1], got {self.usable_fraction}")
        if self.phi_samples < 4:
            raise ModelError(f"phi_samples must be >= 4, got {self.phi_samples}")


@dataclass(frozen=True, slots=True)
class EnergyModel:
    """The constants the formulas use, taken once from ``Airframe`` and ``EnergyOptions``."""

    options: EnergyOptions
    gravity_m_s2: float
    air_density_kg_m3: float
    disc_area_m2: float
    efficiency: float
    drag_k_kg_m3: float  # 1/2 C_d rho
    cobot_mass_kg: float
    pair_mass_kg: float
    radius_m: float  # l
    width_m: float  # w
    h_roll_m: float
    h_fly_m: float
    lever_arm_m: float  # c
    rotor_z_m: float  # z_b of the thrust-(+z_P) rotors 1-4 (+h/2, companion/airframe/geometry.py)
    contact_inertia_kg_m2: float  # J_c = J_y + M l^2 (M the pair's mass): rolling, about the contact line
    f_max_rotor_N: float
    battery_energy_J: float  # one battery, after energy_source
    capacity_energy_J: float
    paper_energy_J: float
    sin_phi: Array
    cos_phi: Array

    @property
    def roll_energy_J(self) -> float:
        return self.options.roll_batteries * self.battery_energy_J * self.options.usable_fraction

    @property
    def fly_energy_J(self) -> float:
        return self.options.fly_batteries * self.battery_energy_J * self.options.usable_fraction

    def energy_J(self, mode: str) -> float:
        return self.roll_energy_J if mode == "roll" else self.fly_energy_J


def build_model(cfg: Airframe, options: EnergyOptions | None = None) -> EnergyModel:
    """Freeze the numbers of ``cfg`` (any world, any ``--set``) the energy formulas need."""
    opts = options or EnergyOptions()
    c = opts.lever_arm_m if opts.lever_arm_m is not None else cfg.cobot.c_m
    battery = cfg.cobot.battery
    e_one = battery.energy_J if opts.energy_source is EnergySource.CAPACITY else battery.paper_stated_energy_J
    phi = (np.arange(opts.phi_samples) + 0.5) * (2.0 * math.pi / opts.phi_samples)
    l = cfg.pair.cylinder_radius_m
    return EnergyModel(
        options=opts,
        gravity_m_s2=cfg.world.gravity_m_s2,
        air_density_kg_m3=cfg.world.air_density_kg_m3,
        disc_area_m2=cfg.cobot.disc_area_m2,
        efficiency=cfg.cobot.efficiency.total,
        drag_k_kg_m3=0.5 * cfg.cobot.drag_coefficient * cfg.world.air_density_kg_m3,
        cobot_mass_kg=cfg.cobot.mass_kg,
        pair_mass_kg=cfg.pair_mass_kg(),
        radius_m=cfg.pair.cylinder_radius_m,
        width_m=cfg.pair.cylinder_width_m,
        h_roll_m=cfg.pair.height_rotor_to_rotor_m,
        h_fly_m=cfg.cobot.height_rotor_to_base_m,
        lever_arm_m=c,
        rotor_z_m=0.5 * cfg.pair.height_rotor_to_rotor_m,
        contact_inertia_kg_m2=cfg.pair_inertia_kg_m2()[1] + cfg.pair_mass_kg() * l * l,
        f_max_rotor_N=cfg.cobot.max_thrust_rotor_N,
        battery_energy_J=e_one,
        capacity_energy_J=battery.energy_J,
        paper_energy_J=battery.paper_stated_energy_J,
        sin_phi=np.sin(phi),
        cos_phi=np.cos(phi),
    )


def box_area_m2(h_m: float, l_m: float, w_m: float, angle_rad: ArrayLike) -> Array:
    """Paper eq. (Ax): A = (h |cos a| + 2 l |sin a|) w."""
    a = np.asarray(angle_rad, dtype=np.float64)
    return (h_m * np.abs(np.cos(a)) + 2.0 * l_m * np.abs(np.sin(a))) * w_m


def static_resistance_N(model: EnergyModel, slope_rad: ArrayLike, crr: ArrayLike) -> Array:
    """F_s = 2 m g (sin theta + C_rr cos theta): what the rolling pair pushes against at v -> 0."""
    th = np.asarray(slope_rad, dtype=np.float64)
    out: Array = model.pair_mass_kg * model.gravity_m_s2 * (np.sin(th) + np.asarray(crr) * np.cos(th))
    return out


def roll_drag_area_m2(model: EnergyModel) -> Array:
    """The rolling drag area: a scalar (MEAN, WORST) or one value per sample angle (PER_ANGLE)."""
    h, l, w = model.h_roll_m, model.radius_m, model.width_m
    mode = model.options.roll_area
    if mode is RollArea.MEAN:
        return np.asarray((2.0 / math.pi) * (h + 2.0 * l) * w)
    if mode is RollArea.WORST:
        return np.asarray(math.hypot(h, 2.0 * l) * w)
    return (h * np.abs(model.cos_phi) + 2.0 * l * np.abs(model.sin_phi)) * w


def roll_rotor_thrust_N(model: EnergyModel, v_m_s: ArrayLike, f_static_N: ArrayLike) -> Array:
    """Signed thrust-equivalent |tau| / (4 c) * sign(tau) per active rotor, trailing axis = phi."""
    v = np.asarray(v_m_s, dtype=np.float64)[..., None]
    drag = model.drag_k_kg_m3 * roll_drag_area_m2(model) * v * v
    tau = (np.asarray(f_static_N, dtype=np.float64)[..., None] + drag) * model.radius_m
    out: Array = tau / (4.0 * model.lever_arm_m) + np.zeros_like(model.sin_phi)
    return out


def roll_power_W(model: EnergyModel, v_m_s: ArrayLike, f_static_N: ArrayLike) -> Array:
    """Electrical power (W) of the rolling pair at speed v against static resistance F_s.

    v and F_s broadcast; the revolution is averaged on a trailing axis that is removed. NaN where
    a rotor would need more than its thrust limit.
    """
    v = np.asarray(v_m_s, dtype=np.float64)
    f_signed = roll_rotor_thrust_N(model, v, f_static_N)
    f = np.abs(f_signed)
    sigma = np.sign(f_signed)
    vv = v[..., None]
    sin_p, cos_p = model.sin_phi, model.cos_phi
    inflow = model.options.roll_inflow
    if inflow is RollInflow.KINEMATIC:
        omega = vv / model.radius_m
        c, zb = model.lever_arm_m, model.rotor_z_m
        v_axial = sigma * omega * c + vv * sin_p
        u2 = vv * vv + 2.0 * vv * omega * (sigma * c * sin_p + zb * cos_p) + omega * omega * (c * c + zb * zb)
        v_edge = np.sqrt(np.maximum(u2 - v_axial * v_axial, 0.0))
    elif inflow is RollInflow.TRANSLATION:
        v_axial = vv * sin_p + 0.0 * f
        v_edge = vv * np.abs(cos_p) + 0.0 * f
    else:
        v_axial = np.zeros_like(f)
        v_edge = np.zeros_like(f)
    p = rotor_electrical_power_W(
        f, v_axial, v_edge, model.air_density_kg_m3, model.disc_area_m2, model.efficiency
    )
    power: Array = 4.0 * p.mean(axis=-1)
    return np.where(f.max(axis=-1) <= model.f_max_rotor_N, power, np.nan)


def fly_tilt_rad(model: EnergyModel, v_m_s: ArrayLike, slope_rad: ArrayLike) -> Array:
    """Forward tilt a of the thrust from the vertical that holds height at speed v on slope theta.

    Root of G(a) = m g sin a - D(a) cos(a + theta) on [0, pi/2 - theta): G(0) < 0 < G(end). The
    smallest root (the one reached accelerating from rest): a scan brackets the first sign change,
    the Illinois variant of regula falsi closes the bracket (superlinear, never leaves it).
    """
    v, th = np.broadcast_arrays(np.asarray(v_m_s, dtype=np.float64), np.asarray(slope_rad, dtype=np.float64))
    mg = model.cobot_mass_kg * model.gravity_m_s2
    to_velocity = model.options.fly_area_angle is FlyAreaAngle.TO_VELOCITY
    kv2 = model.drag_k_kg_m3 * v * v

    def g_fn(a: Array) -> Array:
        b = a + th[..., None] if a.ndim > th.ndim else a + th
        kk = kv2[..., None] if a.ndim > th.ndim else kv2
        area = box_area_m2(model.h_fly_m, model.radius_m, model.width_m, b if to_velocity else a)
        out: Array = mg * np.sin(a) - kk * area * np.cos(b)
        return out

    top = 0.5 * math.pi - th
    scan = np.linspace(0.0, 1.0, _PITCH_SCAN_POINTS)
    grid = top[..., None] * scan
    grid[..., -1] = top * (1.0 - 1e-12)
    gv = g_fn(grid)
    first = np.argmax(gv >= 0.0, axis=-1)
    first = np.maximum(first, 1)
    lo = np.take_along_axis(grid, (first - 1)[..., None], axis=-1)[..., 0]
    hi = np.take_along_axis(grid, first[..., None], axis=-1)[..., 0]
    g_lo = np.take_along_axis(gv, (first - 1)[..., None], axis=-1)[..., 0]
    g_hi = np.take_along_axis(gv, first[..., None], axis=-1)[..., 0]
    side = np.zeros(lo.shape, dtype=np.int8)  # which end was replaced last (Illinois halving)
    best, g_best = np.where(-g_lo < g_hi, lo, hi), np.minimum(-g_lo, g_hi)
    for _ in range(_PITCH_ILLINOIS_MAX):
        denom = g_hi - g_lo
        secant = (lo * g_hi - hi * g_lo) / np.where(denom > 0.0, denom, 1.0)
        x = np.where(denom > 0.0, secant, 0.5 * (lo + hi))
        x = np.clip(x, lo, hi)
        gx = g_fn(x)
        closer = np.abs(gx) < g_best
        moved = float(np.max(np.abs(np.where(closer, x - best, 0.0)), initial=0.0))
        best, g_best = np.where(closer, x, best), np.where(closer, np.abs(gx), g_best)
        pos = gx >= 0.0
        lo, g_lo_new = np.where(pos, lo, x), np.where(pos, g_lo, gx)
        hi, g_hi_new = np.where(pos, x, hi), np.where(pos, gx, g_hi)
        g_lo = np.where(pos & (side == 1), 0.5 * g_lo_new, g_lo_new)  # lo kept twice: halve it
        g_hi = np.where(~pos & (side == -1), 0.5 * g_hi_new, g_hi_new)
        side = np.where(pos, 1, -1).astype(np.int8)
        if moved < _PITCH_TOL_RAD:
            break
    tilt: Array = best
    return tilt


@dataclass(frozen=True, slots=True)
class FlyState:
    """Steady flight: tilt a (rad, forward from vertical), total thrust and drag (N), power (W)."""

    tilt_rad: Array
    thrust_N: Array
    drag_N: Array
    power_W: Array


def fly_state(model: EnergyModel, v_m_s: ArrayLike, slope_rad: ArrayLike) -> FlyState:
    """Tilt, thrust, drag and electrical power of one Cobot flying at v along slope theta."""
    v, th = np.broadcast_arrays(np.asarray(v_m_s, dtype=np.float64), np.asarray(slope_rad, dtype=np.float64))
    a = fly_tilt_rad(model, v, th)
    b = a + th
    angle = b if model.options.fly_area_angle is FlyAreaAngle.TO_VELOCITY else a
    drag = model.drag_k_kg_m3 * box_area_m2(model.h_fly_m, model.radius_m, model.width_m, angle) * v * v
    mg = model.cobot_mass_kg * model.gravity_m_s2
    thrust = np.hypot(mg + drag * np.sin(th), drag * np.cos(th))
    f = 0.25 * thrust
    v_axial = model.options.alpha_sign * v * np.sin(b)
    v_edge = v * np.abs(np.cos(b))
    p = 4.0 * rotor_electrical_power_W(
        f, v_axial, v_edge, model.air_density_kg_m3, model.disc_area_m2, model.efficiency
    )
    power = np.where(f <= model.f_max_rotor_N, p, np.nan)
    return FlyState(a, thrust, drag, power)


def fly_power_W(model: EnergyModel, v_m_s: ArrayLike, slope_rad: ArrayLike) -> Array:
    """Electrical power (W) of one Cobot flying at v along slope theta at constant height."""
    return fly_state(model, v_m_s, slope_rad).power_W


def range_m(energy_J: float, v_m_s: ArrayLike, power_W: ArrayLike) -> Array:
    """Steady range E v / P (m); +inf where the power is zero (coasting), NaN where infeasible."""
    v = np.asarray(v_m_s, dtype=np.float64)
    p = np.asarray(power_W, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        finite = energy_J * v / np.where(p > 0.0, p, 1.0)
        out: Array = np.where(p > 0.0, finite, np.where(p == 0.0, np.inf, np.nan))
    return out
