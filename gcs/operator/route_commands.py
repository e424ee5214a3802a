"""``route N E [crr] [terrain] [slope_deg] [max_time]``: roll or fly from the pair to (N, E).

The leg from the leading Cobot's position (world NED) to the point is planned by
``gcs/planner`` on ``terrain`` with the C_rr the operator assumes (``crr``) overlaid with what
the companion has learnt so far (``fleet.ground``), and printed as runs of one mode. The plan
stays in force: each new C_rr estimate is checked against the ground it assumed, and where they
differ (``gcs/planner/replan.py``) the rest of the leg is planned again, which the console shows
as a MISSION event. ``route`` with no point (N = nan) forgets it. ``go`` carries out a route
that only rolls: one ROLL_DISTANCE of its length at its mean speed, along the pair's axis
(``replan.roll_command``; a flown segment or a leg the axis does not point along is refused).
"""

from __future__ import annotations

import math
import weakref
from typing import TYPE_CHECKING

from companion.airframe import load_airframe
from gcs.fleet.ground_map import GroundPoint
from gcs.session.session import CommandResult, GcsSession, refused
from mavlink_dialect.generated import shapeshifter as mavlink

from .table import Param, register

if TYPE_CHECKING:
    from gcs.planner.plan import Plan
    from gcs.planner.replan import RouteWatch

# The route in force per session (the console's): ``go`` carries it out, estimates replan it.
_ROUTES: weakref.WeakKeyDictionary[GcsSession, tuple[RouteWatch, float]] = weakref.WeakKeyDictionary()


def _draw(session: GcsSession, plan: Plan) -> None:
    """The plan into the session's recording, if it records (``TelemetryRecorder.log_route``)."""
    log_route = getattr(session.sink, "log_route", None)
    if log_route is not None:
        log_route([(s.start_ne, s.end_ne, s.mode, s.speed_m_s) for s in plan.segments])


def _runs(plan: Plan) -> str:
    """Consecutive segments of one mode merged: "roll 0-120 m @0.26 m/s, fly ..."."""
    out: list[str] = []

    def run(c: tuple[str, float, float, float]) -> str:
        return f"{c[0]} {c[1]:.0f}-{c[2]:.0f} m @{c[3] / max(c[2] - c[1], 1e-9):.2f} m/s"

    at = 0.0
    cur: tuple[str, float, float, float] | None = None  # mode, start, end, time-weighted speed sum
    for s in plan.segments:
        if cur is not None and cur[0] == s.mode:
            cur = (cur[0], cur[1], at + s.distance_m, cur[3] + s.speed_m_s * s.distance_m)
        else:
            if cur is not None:
                out.append(run(cur))
            cur = (s.mode, at, at + s.distance_m, s.speed_m_s * s.distance_m)
        at += s.distance_m
    if cur is not None:
        out.append(run(cur))
    return ", ".join(out)


@register(
    "route",
    "plan roll/fly from the pair to N,E on the learnt C_rr, replan as it learns ('route nan' ends it)",
    False,
    Param("north_m", float, math.nan),
    Param("east_m", float, 0.0),
    Param("crr", float, 0.02, "the C_rr assumed where nothing was learnt"),
    Param("terrain", str, "flat"),
    Param("slope_deg", float, 5.0, "of the slope terrain"),
    Param("max_time_s", float, 0.0, "0: range-optimal, else a time budget"),
    Param("world", str, "titan", "the airframe's world (as --world)"),
)
def route(
    session: GcsSession,
    north_m: float,
    east_m: float,
    crr: float,
    terrain: str,
    slope_deg: float,
    max_time_s: float,
    world: str,
) -> CommandResult:
    from companion.airframe.loader import ConfigError
    from gcs.planner.plan import PlanError
    from gcs.planner.replan import RouteGoal, RouteWatch, make_plan, overlay
    from gcs.planner.route import RouteError
    from sitl_models.api import TERRAIN_NAMES, GroundError, ModelError, build_model, uniform_field

    if math.isnan(north_m):
        with session.locked():
            session.fleet.ground_watch = None
        _ROUTES.pop(session, None)
        return CommandResult("route", "planner", True, mavlink.MAV_RESULT_ACCEPTED, "route ended")
    if terrain not in TERRAIN_NAMES:
        return refused("route", "planner", f"unknown terrain {terrain!r}; choose {', '.join(TERRAIN_NAMES)}")
    with session.locked():
        fleet = session.fleet
        comp = fleet.companion
        lead = fleet.cobots.get(comp.imu_sysid) if comp is not None else None
        here = lead.p_world_ned_m if lead is not None else (math.nan, math.nan, math.nan)
        learnt = list(fleet.ground.points)
    if not (math.isfinite(here[0]) and math.isfinite(here[1])):
        return refused("route", "planner", "no position of the pair's leading Cobot yet")
    try:
        assumed = uniform_field(crr)
        budget = max_time_s if max_time_s > 0 else None
        goal = RouteGoal(terrain, (north_m, east_m), assumed, slope_deg, budget)
        cfg = load_airframe(world)
        model = build_model(cfg)
        watch = RouteWatch(model, goal, (here[0], here[1]))
        if learnt:  # plan on what is known already
            watch.ground = overlay(assumed, learnt)
            watch.plan = make_plan(model, goal, watch.ground, (here[0], here[1]))
    except (ConfigError, GroundError, ModelError, PlanError, RouteError, ValueError) as exc:
        return refused("route", "planner", str(exc))

    def on_estimate(p: GroundPoint) -> str | None:
        try:
            r = watch.on_estimate(p, session.fleet.ground.points)
        except (PlanError, RouteError, ValueError) as exc:
            return f"replanning failed: {exc}"
        if r is None:
            return None
        _draw(session, r.plan)
        return r.line()

    with session.locked():
        session.fleet.ground_watch = on_estimate
    _ROUTES[session] = (watch, cfg.pair.cylinder_radius_m)
    plan = watch.plan
    _draw(session, plan)
    text = (
        f"{plan.total_energy_J / 1e3:.2f} kJ, {plan.total_time_s:.0f} s: {_runs(plan)}; "
        f"always roll {plan.always_roll_J / 1e3:.2f} kJ, always fly {plan.always_fly_J / 1e3:.2f} kJ"
    )
    return CommandResult("route", "planner", True, mavlink.MAV_RESULT_ACCEPTED, text)


@register("go", "carry out the route in force: one roll along the pair's axis (rolling routes only)", False)
def go(session: GcsSession) -> CommandResult:
    from gcs.planner.replan import roll_command, rolling_direction_ne

    from .pair_commands import roll

    held = _ROUTES.get(session)
    if held is None:
        return refused("go", "planner", "no route: plan one with 'route N E' first")
    watch, radius_m = held
    with session.locked():
        fleet = session.fleet
        comp = fleet.companion
        base = fleet.cobots.get(comp.base_sysid) if comp is not None else None
        q = base.q_ned_frd if base is not None else None
        limit = comp.max_roll_rate_rad_s if comp is not None else math.nan
    if q is None:
        return refused("go", "planner", "no attitude of the pair's base Cobot yet")
    try:
        # Capped at the companion's reported limit; unreported, the companion judges the rate.
        cap = limit if math.isfinite(limit) else math.inf
        distance_m, rate = roll_command(watch.plan, rolling_direction_ne(q), radius_m, cap)
    except ValueError as exc:
        return refused("go", "planner", str(exc))
    return roll(session, "distance", distance_m, rate)
