"""Choose roll or fly and the speed per segment: least energy, optionally within a time budget.

Cost of a segment of length d in a mode at speed v: energy d P(v) / v and time d / v, where P is
the energy model's steady electrical power (``sitl_models.energy.model``): the docked pair's
``roll_power_W`` against F_s = 2 m g (sin theta + C_rr cos theta), or two Cobots each drawing
``fly_power_W`` (both fly when the pair is undocked). With the default battery options (two
batteries roll, one flies) "roll costs fewer J/m" is exactly the heat map's "rolling range >
flying range".

A time budget is met by pricing time: each segment and mode minimises (P(v) + lam) / v per metre
(lam in J/s; lam = 0 is the range-optimal speed, the energy model's own optimiser), and lam is
raised by bisection until the plan's time fits ``max_time_s``: the least-energy plan at that
time among the plans the price reaches.

Transitions (``transition_costs``, docs/planner.md): a roll run pays its start and stop ramps
(``ramp_costs``: the companion's ramp acceleration, the feedforward J_c a on the rolling torque),
a fly run what ``go`` does around the flight, step by step (the upright roll, the top's lift-off
and climbs, the base's take-off and landing, the docking's descents and waits; vertical moves at
the vehicles' PX4 limits with the drag against them). A dynamic program over segments x {roll,
fly} adds them per boundary, so a short switch is taken only where it saves more than they cost.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from sitl_models.api import (
    EnergyModel,
    box_area_m2,
    fly_power_W,
    maximise_range,
    optimal_fly,
    optimal_roll_from_resistance,
    roll_power_W,
    rotor_electrical_power_W,
    static_resistance_N,
)

from .route import RouteSegment

Array = NDArray[np.float64]
MODES = ("roll", "fly")
FLYING_COBOTS = 2
_LAM_MAX_J_S = 1e7
_LAM_BISECTIONS = 48
_RAMP_SAMPLES = 16
# The companion's undocking (companion/pair/undocking.py): the hold once upright, the lift-off ramp.
UPRIGHT_HOLD_S = 0.5
UPRIGHT_CRR = 0.02  # the ground under the pair while it turns upright (not known here)
LIFT_RAMP_S = 0.5


@dataclass(frozen=True, slots=True)
class DockingParams:
    """The companion's docking and undocking settings the transitions are priced with (the GCS may
    not import ``companion.pair``; tests/gcs/test_planner.py keeps these equal to its
    ``DockingParams``)."""

    approach_height_m: float = 1.0
    approach_speed_m_s: float = 0.5  # the top's path to its approach point
    approach_accel_m_s2: float = 0.5
    align_settle_s: float = 1.0
    descent_rate_m_s: float = 0.2
    lift_height_m: float = 1.5
    prestream_s: float = 0.6
    upright_rate_rad_s: float = 0.8
    lift_thrust_factor: float = 1.3


@dataclass(frozen=True, slots=True)
class RollRamp:
    """The companion's roll ramp (``RollLimits.accel_rad_s2``; tests/gcs/test_planner.py keeps it
    equal): a roll run speeds up from rest and slows down to rest at this angular acceleration,
    the feedforward J_c alpha on top of the rolling torque."""

    accel_rad_s2: float = 3.0


@dataclass(frozen=True, slots=True)
class FlightParams:
    """How ``go`` flies a run and the vehicles' PX4 parameters its steps follow (the SITL's
    defaults; tests/gcs/test_planner.py keeps them equal to ``vehicle_params`` and to
    ``gcs/operator/route_commands.py``, which flies by these)."""

    fly_alt_m: float = 3.0  # both Cobots fly this high above the terrain
    head_start_s: float = 2.0  # the top heads out this long before the base is armed
    rest_s: float = 2.0  # docked again, the pair rests (gyro bias), rotors stopped
    spoolup_s: float = 1.0  # COM_SPOOLUP_TIME: the base idles after arming
    takeoff_speed_m_s: float = 1.5  # MPC_TKO_SPEED
    land_speed_m_s: float = 0.7  # MPC_LAND_SPEED
    land_trigger_s: float = 0.3  # the land detector's hold (LNDMC_TRIG_TIME)
    disarm_land_s: float = 2.0  # COM_DISARM_LAND
    dock_pose_s: float = 1.5  # the base turns into its dock pose (the SITL's dock_pose_duration_s)
    climb_speed_m_s: float = 3.0  # MPC_Z_VEL_MAX_UP
    descent_speed_m_s: float = 1.5  # MPC_Z_VEL_MAX_DN
    acc_up_m_s2: float = 2.0  # MPC_ACC_UP_MAX
    acc_down_m_s2: float = 1.0  # MPC_ACC_DOWN_MAX
    acc_hor_m_s2: float = 1.0  # MPC_ACC_HOR


class PlanError(ValueError):
    """A plan that cannot be made (bad input, infeasible route or time budget); says why."""


@dataclass(frozen=True, slots=True)
class Transition:
    kind: str  # "undock" (roll -> fly) or "dock" (fly -> roll)
    energy_J: float
    time_s: float


@dataclass(frozen=True, slots=True)
class PlannedSegment:
    start_ne: tuple[float, float]
    end_ne: tuple[float, float]
    mode: str
    speed_m_s: float
    distance_m: float
    slope_deg: float
    crr: float
    energy_J: float
    time_s: float


@dataclass(frozen=True, slots=True)
class Plan:
    segments: list[PlannedSegment]
    transitions: list[tuple[int, Transition]]  # (index of the segment it precedes, transition)
    total_energy_J: float
    total_time_s: float
    always_roll_J: float  # inf where rolling is infeasible somewhere
    always_fly_J: float
    time_price_J_s: float  # lam: 0 for the range-optimal plan
    undock: Transition = field(repr=False, default=Transition("undock", 0.0, 0.0))
    dock: Transition = field(repr=False, default=Transition("dock", 0.0, 0.0))


def hover_power_W(model: EnergyModel) -> float:
    """Electrical hover power of one Cobot (four rotors at m g / 4, still air)."""
    return _thrust_power_W(model, model.cobot_mass_kg * model.gravity_m_s2, 0.0)


def _thrust_power_W(model: EnergyModel, thrust_N: float, v_up_m_s: float) -> float:
    """One Cobot's four rotors making ``thrust_N`` upward while it climbs at ``v_up_m_s`` (< 0:
    descends): the air crosses the discs axially (``rotor_electrical_power_W``)."""
    f = max(thrust_N, 0.0) / 4.0
    return 4.0 * float(
        rotor_electrical_power_W(
            f, v_up_m_s, 0.0, model.air_density_kg_m3, model.disc_area_m2, model.efficiency
        )
    )


def vertical_move(
    model: EnergyModel, height_m: float, v_max_m_s: float, a_start_m_s2: float, a_stop_m_s2: float
) -> tuple[float, float]:
    """(energy J, time s) of one Cobot climbing (height > 0) or descending from rest to rest.

    A trapezoidal speed profile, as the vehicle's auto modes fly it: up to ``v_max`` at
    ``a_start``, down to rest at ``a_stop`` (a triangle when the height is too short). The thrust
    is m (g + a) while the climb speeds up and m (g - a) while it slows (descending the other way
    round), plus the drag 1/2 C_d rho (2 l w) v^2 against the motion (on Titan 2 N at 1.5 m/s,
    twice the weight), the power the rotors' at that thrust with the climb's axial inflow
    (Glauert, as the SITL); midpoint rule, 16 points per phase.
    """
    h = abs(height_m)
    if h <= 0.0:
        return 0.0, 0.0
    up = 1.0 if height_m > 0.0 else -1.0
    a1, a2 = a_start_m_s2, a_stop_m_s2
    v = min(v_max_m_s, math.sqrt(2.0 * h * a1 * a2 / (a1 + a2)))
    t1, t2 = v / a1, v / a2
    t_cruise = max(h - 0.5 * v * (t1 + t2), 0.0) / v
    mg = model.cobot_mass_kg * model.gravity_m_s2
    m = model.cobot_mass_kg
    # drag of the vertical motion on the Cobot's top-view area 2 l w (the box at 90 deg)
    k_drag = model.drag_k_kg_m3 * float(
        box_area_m2(model.h_fly_m, model.radius_m, model.width_m, 0.5 * math.pi)
    )

    def power(accel_up: float, speed: float) -> float:
        return _thrust_power_W(model, mg + m * accel_up + up * k_drag * speed * speed, up * speed)

    energy = power(0.0, v) * t_cruise
    k = (np.arange(_RAMP_SAMPLES) + 0.5) / _RAMP_SAMPLES
    for t_phase, accel_up, rising in ((t1, up * a1, True), (t2, -up * a2, False)):
        for x in k:
            energy += power(accel_up, v * (x if rising else 1.0 - x)) * t_phase / _RAMP_SAMPLES
    return energy, t1 + t_cruise + t2


def transition_costs(
    model: EnergyModel,
    docking: DockingParams | None = None,
    flight: FlightParams | None = None,
    ramp: RollRamp | None = None,
) -> tuple[Transition, Transition]:
    """(undock, dock): what ``go``'s fly run does around the flight itself, step by step, from
    hover power, the climbs' and descents' power and the vehicles' and companion's settings.

    Undock (the pair at rest, docked): it rolls upright (a quarter turn on average, at the
    companion's ``upright_rate``: priced as a roll of l pi / 2 with both ramps, on C_rr 0.02),
    the top lifts off at 1.3 x its weight for 0.5 s and climbs ``lift_height_m``, heads out and
    climbs to ``fly_alt_m`` while the base, ``head_start_s`` later, idles ``spoolup_s`` and takes
    off to ``fly_alt_m`` - 0.5 m; the top hovers meanwhile. Dock (both at the run's end): each
    Cobot's speed-up and slow-down along the run (v / a_hor, at hover power), the base lands
    (``land_speed``, the land detector, ``disarm_land_s``: the top hovers), the base turns into its
    dock pose while the top's offboard stream starts, the top descends to
    ``approach_height_m`` above the pair's top along the companion's approach path (a trapezoid at
    ``approach_speed_m_s`` and ``approach_accel_m_s2``), settles ``align_settle_s`` and descends
    the rest at ``descent_rate_m_s``, then the pair rests ``rest_s``. Not priced: the docking's
    wait until the top holds within 6 cm of its approach point and 1.5 cm of the base's axis
    (docs/planner.md: measured 5-6 s of hover).
    """
    p = docking or DockingParams()
    fl = flight or FlightParams()
    r = ramp or RollRamp()
    p_h = hover_power_W(model)
    mg = model.cobot_mass_kg * model.gravity_m_s2
    l = model.radius_m
    # upright: a quarter turn (the mean of a uniform angle) at the upright rate, both ramps
    v_up = p.upright_rate_rad_s * l
    fs = static_resistance_N(model, 0.0, UPRIGHT_CRR)
    p_roll = roll_power_W(model, v_up, fs)
    e_a, e_b, t_half = ramp_costs(model, np.asarray(v_up), fs, p_roll, r)
    t_upright = 0.5 * math.pi * l / v_up + 2.0 * float(t_half) + UPRIGHT_HOLD_S
    e_upright = float(p_roll) * 0.5 * math.pi * l / v_up + float(e_a) + float(e_b)
    # the top lifts off and climbs; then to the flying height, heading out
    e_lift = _thrust_power_W(model, p.lift_thrust_factor * mg, 0.0) * LIFT_RAMP_S
    e_climb, t_climb = vertical_move(
        model, p.lift_height_m, fl.climb_speed_m_s, fl.acc_up_m_s2, fl.acc_down_m_s2
    )
    e_up2, t_up2 = vertical_move(
        model, fl.fly_alt_m - p.lift_height_m, fl.climb_speed_m_s, fl.acc_up_m_s2, fl.acc_down_m_s2
    )
    e_tko, t_tko = vertical_move(
        model, fl.fly_alt_m - 0.5, fl.takeoff_speed_m_s, fl.acc_up_m_s2, fl.acc_down_m_s2
    )
    t_wait = fl.head_start_s + fl.spoolup_s + t_tko  # the top airborne, waiting for the base
    e_top = e_lift + e_climb + p_h * t_wait + (e_up2 - p_h * t_up2)
    t_undock = t_upright + LIFT_RAMP_S + t_climb + t_wait
    undock = Transition("undock", e_upright + e_top + e_tko, t_undock)
    # both slow down at the end (and sped up at the start): v / a_hor each at hover power
    v_fly = float(optimal_fly(model, 0.0).speed_m_s)
    t_speed = v_fly / fl.acc_hor_m_s2
    e_land, t_land = vertical_move(model, -fl.fly_alt_m, fl.land_speed_m_s, fl.acc_down_m_s2, fl.acc_up_m_s2)
    t_landed = t_land + fl.land_trigger_s + fl.disarm_land_s
    e_desc, t_desc = vertical_move(
        model,
        -(fl.fly_alt_m - p.approach_height_m - l),
        p.approach_speed_m_s,
        p.approach_accel_m_s2,
        p.approach_accel_m_s2,
    )
    t_final = p.approach_height_m / p.descent_rate_m_s
    t_prepare = fl.dock_pose_s + p.prestream_s  # the base into its dock pose, the top into Offboard
    t_top = t_landed + t_prepare + p.align_settle_s + t_final  # the top hovering
    e_dock = FLYING_COBOTS * p_h * t_speed + e_land + e_desc + p_h * t_top
    t_dock = t_speed + t_landed + t_prepare + t_desc + p.align_settle_s + t_final + fl.rest_s
    return undock, Transition("dock", e_dock, t_dock)


def ramp_costs(
    model: EnergyModel, v_m_s: Array, f_static_N: Array, steady_W: Array, ramp: RollRamp | None = None
) -> tuple[Array, Array, Array]:
    """(start, stop, time): what speeding a roll up from rest to v and slowing it to rest cost
    beyond rolling the ramps' distance steadily at v (J each, s each; arrays as v).

    Over a ramp of T = v / (l a) the speed rises (falls) linearly and the rotors make the
    rolling torque plus (minus) J_c a: the energy model's rolling power against F_s +- J_c a / l,
    averaged over ``_RAMP_SAMPLES`` speeds (midpoint rule). The ramp covers v T / 2, which the
    steady price (``steady_W``, the segment's rolling power at v) already counts as P T / 2: that
    is subtracted; the time lost is T / 2.
    Slowing down is not free: the rotors brake the pair (their power does not come back), unless
    the ground alone decelerates it faster than a (F_s l > J_c a, the sign of the torque turns).
    A ramp beyond the rotors' thrust (NaN power: the companion scales it and takes longer) is
    priced at the steady power."""
    r = ramp or RollRamp()
    v = np.asarray(v_m_s, dtype=np.float64)
    fs = np.asarray(f_static_N, dtype=np.float64)
    a = r.accel_rad_s2
    t_ramp = v / (model.radius_m * a)
    k = (np.arange(_RAMP_SAMPLES) + 0.5) / _RAMP_SAMPLES
    vk = v[..., None] * k
    df = model.contact_inertia_kg_m2 * a / model.radius_m
    steady = np.asarray(steady_W, dtype=np.float64)
    half = 0.5 * t_ramp
    costs = []
    for sign in (1.0, -1.0):  # speeding up, slowing down
        with np.errstate(invalid="ignore"):
            p = roll_power_W(model, vk, fs[..., None] + sign * df).mean(axis=-1)
        extra = p * t_ramp - steady * half
        costs.append(np.where(np.isfinite(extra), extra, steady * half))
    e_start, e_stop = costs
    return np.maximum(e_start, 0.0), np.maximum(e_stop, 0.0), half


def _mode_speeds(model: EnergyModel, segs: list[RouteSegment], lam: float) -> tuple[Array, Array]:
    """Per segment, (speed (m/s), power (W)) in each mode at time price lam: arrays (n, 2)."""
    th = np.radians([s.slope_deg for s in segs])
    crr = np.array([s.crr for s in segs])
    fs = static_resistance_N(model, th, crr)
    if lam == 0.0:
        roll = optimal_roll_from_resistance(model, fs)
        v_roll, p_roll = roll.speed_m_s, roll.power_W
        v_fly = optimal_fly(model, th).speed_m_s
    else:
        v_roll = maximise_range(
            lambda v: roll_power_W(model, v, fs[..., None]) + lam, 1.0, fs.shape
        ).speed_m_s
        p_roll = np.where(fs > 0.0, roll_power_W(model, v_roll, np.where(fs > 0.0, fs, 1.0)), 0.0)
        coast = fs <= 0.0
        if np.any(coast):
            p_roll[coast] = roll_power_W(model, v_roll[coast], fs[coast])
        v_fly = maximise_range(
            lambda v: FLYING_COBOTS * fly_power_W(model, v, th[..., None]) + lam, 1.0, th.shape
        ).speed_m_s
    p_fly = FLYING_COBOTS * fly_power_W(model, v_fly, th)
    return np.stack([v_roll, v_fly], axis=-1), np.stack([p_roll, p_fly], axis=-1)


def _dp(
    seg_cost: Array, trans_cost: Array, end_cost: Array, allowed: tuple[int, ...]
) -> tuple[list[int], float]:
    """Least-cost mode sequence over segments (rows) x modes; inf where no sequence is feasible.

    ``trans_cost[i, k, m]``: entering segment i in mode m from mode k (row 0: from the start
    mode, the same cost for either k), ``end_cost[m]``: ending the leg in mode m."""
    n = seg_cost.shape[0]
    cost = np.full((n, 2), math.inf)
    back = np.zeros((n, 2), dtype=np.int64)
    for m in allowed:
        cost[0, m] = seg_cost[0, m] + trans_cost[0, 0, m]
    for i in range(1, n):
        for m in allowed:
            options = [cost[i - 1, k] + trans_cost[i, k, m] for k in (0, 1)]
            k_best = int(np.argmin(options))
            cost[i, m] = options[k_best] + seg_cost[i, m]
            back[i, m] = k_best
    final = cost[-1] + end_cost
    m_end = int(np.argmin(final))
    total = float(final[m_end])
    modes = [m_end]
    for i in range(n - 1, 0, -1):
        modes.append(int(back[i, modes[-1]]))
    return modes[::-1], total


def _boundaries(
    n: int, start: int | None, trans: tuple[Transition, Transition], stop: Array, begin: Array, field_: str
) -> tuple[Array, Array]:
    """Per boundary (n, 2, 2) and at the end (2,): energy or time (``field_``) of the transitions
    and of the roll runs' ramps. A roll run pays its start ramp (``begin``) on its first segment
    and its stop ramp (``stop``) after its last; a fly run its undock and dock. ``start`` None
    prices the leg alone: nothing at either end."""
    undock, dock = (getattr(t, field_) for t in trans)
    out = np.zeros((n, 2, 2))
    end = np.zeros(2)
    for i in range(1, n):
        out[i, 0, 1] = stop[i - 1] + undock  # roll -> fly
        out[i, 1, 0] = dock + begin[i]  # fly -> roll
    if start is not None:
        out[0, :, 0] = begin[0] if start == 0 else dock + begin[0]
        out[0, :, 1] = undock if start == 0 else 0.0
        end[0] = stop[-1]
        end[1] = dock  # a fly run ends docked again (``go``)
    return out, end


def _solve(
    model: EnergyModel,
    segs: list[RouteSegment],
    lam: float,
    trans: tuple[Transition, Transition],
    start: int | None,
    allowed: tuple[int, ...] = (0, 1),
    ramp: RollRamp | None = None,
) -> tuple[list[int], Array, Array, Array, float, float]:
    """Modes, speeds, energies and times per segment, total energy and time (transitions and
    ramps in)."""
    v, p = _mode_speeds(model, segs, lam)
    d = np.array([s.distance_m for s in segs])[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        energy = np.where(np.isfinite(p) & (v > 0.0), d * p / v, math.inf)
        time = np.where(np.isfinite(energy), d / v, math.inf)
    fs = static_resistance_N(model, np.radians([s.slope_deg for s in segs]), [s.crr for s in segs])
    e_up, e_dn, t_ramp = ramp_costs(model, v[:, 0], fs, p[:, 0], ramp)
    e_up, e_dn, t_ramp = (np.where(np.isfinite(x), x, 0.0) for x in (e_up, e_dn, t_ramp))
    te, end_e = _boundaries(len(segs), start, trans, e_dn, e_up, "energy_J")
    tt, end_t = _boundaries(len(segs), start, trans, t_ramp, t_ramp, "time_s")
    modes, _ = _dp(energy + lam * time, te + lam * tt, end_e + lam * end_t, allowed)
    rows = np.arange(len(segs))
    e_seg, t_seg = energy[rows, modes], time[rows, modes]
    prev = [0, *modes[:-1]]
    e_tr = sum(float(te[i, a, b]) for i, (a, b) in enumerate(zip(prev, modes, strict=True)))
    t_tr = sum(float(tt[i, a, b]) for i, (a, b) in enumerate(zip(prev, modes, strict=True)))
    e_tr += float(end_e[modes[-1]])
    t_tr += float(end_t[modes[-1]])
    return modes, v[rows, modes], e_seg, t_seg, float(e_seg.sum()) + e_tr, float(t_seg.sum()) + t_tr


def _transitions(
    model: EnergyModel,
    segs: list[RouteSegment],
    modes: list[int],
    speeds: Array,
    start: int | None,
    trans: tuple[Transition, Transition],
    lam: float,
    ramp: RollRamp | None = None,
) -> list[tuple[int, Transition]]:
    """What the plan does between its segments and at its ends, in order: (index of the segment
    it precedes (len(segs) after the last), Transition). ``start`` / ``stop`` are a roll run's
    ramps, ``undock`` / ``dock`` a fly run's ends."""
    th = np.radians([s.slope_deg for s in segs])
    fs = static_resistance_N(model, th, [s.crr for s in segs])
    p_roll = _mode_speeds(model, segs, lam)[1][:, 0]
    e_up, e_dn, t_ramp = ramp_costs(model, speeds, fs, p_roll, ramp)
    out: list[tuple[int, Transition]] = []
    n = len(segs)
    prev = start if start is not None else modes[0]
    for i, m in enumerate(modes):
        if m != prev or (i == 0 and start is not None):
            if prev == 0 and m == 1 and i > 0:
                out.append((i, Transition("stop", float(e_dn[i - 1]), float(t_ramp[i - 1]))))
            if m == 1 and prev == 0:
                out.append((i, trans[0]))
            if m == 0:
                if prev == 1:
                    out.append((i, trans[1]))
                out.append((i, Transition("start", float(e_up[i]), float(t_ramp[i]))))
        prev = m
    if start is not None:
        if modes[-1] == 0:
            out.append((n, Transition("stop", float(e_dn[-1]), float(t_ramp[-1]))))
        else:
            out.append((n, trans[1]))
    return out


def plan_route(
    model: EnergyModel,
    segs: list[RouteSegment],
    start_mode: str | None = "roll",
    max_time_s: float | None = None,
    docking: DockingParams | None = None,
) -> Plan:
    """The least-energy plan over ``segs`` starting in ``start_mode`` (None: either, no cost), within
    ``max_time_s`` when given. ``PlanError`` when no mode can cross a segment or the time is out of reach."""
    if not segs:
        raise PlanError("no segments to plan")
    for s in segs:
        if not (math.isfinite(s.slope_deg) and -45.0 < s.slope_deg < 45.0):
            raise PlanError(f"segment at {s.start_ne}: slope {s.slope_deg} deg outside (-45, 45)")
        if not (math.isfinite(s.crr) and 0.0 <= s.crr <= 1.0):
            raise PlanError(f"segment at {s.start_ne}: C_rr {s.crr} outside [0, 1]")
    if start_mode is not None and start_mode not in MODES:
        raise PlanError(f"start mode {start_mode!r}: choose roll, fly or any")
    if max_time_s is not None and not (math.isfinite(max_time_s) and max_time_s > 0.0):
        raise PlanError(f"--max-time must be a finite number of seconds > 0, got {max_time_s}")
    start = None if start_mode is None else MODES.index(start_mode)
    trans = transition_costs(model, docking)

    lam = 0.0
    sol = _solve(model, segs, lam, trans, start)
    if not math.isfinite(sol[4]):
        raise PlanError("no mode can cross every segment (rolling and flying both infeasible somewhere)")
    if max_time_s is not None and sol[5] > max_time_s:
        lo, hi = 0.0, 1.0
        while True:
            sol_hi = _solve(model, segs, hi, trans, start)
            if sol_hi[5] <= max_time_s:
                break
            lo, hi = hi, hi * 4.0
            if hi > _LAM_MAX_J_S:
                raise PlanError(
                    f"--max-time {max_time_s:g} s is out of reach: the fastest plan takes {sol_hi[5]:.1f} s"
                )
        for _ in range(_LAM_BISECTIONS):
            mid = math.sqrt(lo * hi) if lo > 0.0 else 0.5 * hi
            sol_mid = _solve(model, segs, mid, trans, start)
            if sol_mid[5] <= max_time_s:
                hi, sol_hi = mid, sol_mid
            else:
                lo = mid
        lam, sol = hi, sol_hi
    modes, speeds, e_seg, t_seg, e_total, t_total = sol
    always = [_solve(model, segs, lam, trans, start, allowed=(m,))[4] for m in (0, 1)]
    planned = [
        PlannedSegment(
            start_ne=s.start_ne,
            end_ne=s.end_ne,
            mode=MODES[m],
            speed_m_s=float(v),
            distance_m=s.distance_m,
            slope_deg=s.slope_deg,
            crr=s.crr,
            energy_J=float(e),
            time_s=float(t),
        )
        for s, m, v, e, t in zip(segs, modes, speeds, e_seg, t_seg, strict=True)
    ]
    transitions = _transitions(model, segs, modes, speeds, start, trans, lam)
    return Plan(planned, transitions, e_total, t_total, always[0], always[1], lam, trans[0], trans[1])
