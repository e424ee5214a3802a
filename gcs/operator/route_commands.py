"""``route N E [crr] [terrain] [slope_deg] [max_time]``: roll or fly from the pair to (N, E).

The leg from the leading Cobot's position (world NED) to the point is planned by
``gcs/planner`` on ``terrain`` with the C_rr the operator assumes (``crr``) overlaid with what
the companion has learnt so far (``fleet.ground``), and printed as runs of one mode. The plan
stays in force: each new C_rr estimate is checked against the ground it assumed, and where they
differ (``gcs/planner/replan.py``) the rest of the leg is planned again, which the console shows
as a MISSION event. ``route`` with no point (N = nan) forgets it. ``go`` carries the route out
run by run (``replan.mode_runs``): a roll run is one ROLL_DISTANCE of its length at its mean
planned speed along the pair's axis (``replan.roll_command``: a run the axis does not point along
is refused), waited for until the pair is DOCKED again; a fly run is the demo's steps (undock,
both Cobots fly to its end at the run's planned speed (DO_REPOSITION's speed), the base lands, the
top docks onto it; heights and waits from ``gcs.planner.plan.FlightParams``, which prices them).
``go run=I`` carries out only the I-th run of the plan as ``route`` made it (not as replanned), so
a mission file can run each as a step and phase of its own (``gcs/missions/titan_crossing.toml``).
"""

from __future__ import annotations

import math
import weakref
from typing import TYPE_CHECKING, Any

from companion.airframe import load_airframe
from gcs.fleet.ground_map import GroundPoint
from gcs.session.session import CommandResult, GcsSession, refused
from mavlink_dialect.generated import shapeshifter as mavlink

from .table import Param, register

if TYPE_CHECKING:
    from gcs.fleet.fleet import Fleet
    from gcs.planner.plan import FlightParams, Plan, PlannedSegment
    from gcs.planner.replan import RouteWatch

# The route in force per session (the console's): ``go`` carries it out, estimates replan it.
# The plan as ``route`` made it is kept beside the watch: ``go run=I`` carries out its runs.
_ROUTES: weakref.WeakKeyDictionary[GcsSession, tuple[RouteWatch, float, Plan]] = weakref.WeakKeyDictionary()


def route_planned(session: GcsSession) -> Plan | None:
    """The plan of the route in force as ``route`` made it (what ``go run=I`` carries out), or None."""
    held = _ROUTES.get(session)
    return held[2] if held is not None else None


def _draw(session: GcsSession, plan: Plan) -> None:
    """The plan into the session's recording, if it records (``TelemetryRecorder.log_route``)."""
    log_route = getattr(session.sink, "log_route", None)
    if log_route is not None:
        log_route([(s.start_ne, s.end_ne, s.mode, s.speed_m_s) for s in plan.segments])


def _draw_energy(session: GcsSession, plan: Plan, index: int) -> None:
    """Run ``index`` (0-based) of ``plan`` begins: its planned cumulative energy into the
    recording, on top of the runs before it (``TelemetryRecorder.log_planned_energy``)."""
    from gcs.planner.replan import run_timelines

    log = getattr(session.sink, "log_planned_energy", None)
    if log is None:
        return
    lines = run_timelines(plan)
    before = sum(line[-1][1] for line in lines[:index])
    with session.locked():
        log(lines[index], before)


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
    Param("crr_map", str, "", "a ground map file (shapeshifter plan --crr-map) instead of crr"),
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
    crr_map: str,
) -> CommandResult:
    from companion.airframe.loader import ConfigError
    from gcs.planner.plan import PlanError
    from gcs.planner.replan import RouteGoal, RouteWatch, make_plan, overlay
    from gcs.planner.route import RouteError
    from sitl_models.api import (
        TERRAIN_NAMES,
        GroundError,
        ModelError,
        build_model,
        load_crr_field,
        uniform_field,
    )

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
        assumed = load_crr_field(crr_map) if crr_map else uniform_field(crr)
        budget = max_time_s if max_time_s > 0 else None
        goal = RouteGoal(terrain, (north_m, east_m), assumed, slope_deg, budget)
        cfg = load_airframe(world)
        model = build_model(cfg)
        watch = RouteWatch(model, goal, (here[0], here[1]))
        if learnt:  # plan on what is known already
            watch.ground = overlay(assumed, learnt, leg=((here[0], here[1]), goal.to_ne))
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
    plan = watch.plan
    _ROUTES[session] = (watch, cfg.pair.cylinder_radius_m, plan)
    _draw(session, plan)
    text = (
        f"{plan.total_energy_J / 1e3:.2f} kJ, {plan.total_time_s:.0f} s: {_runs(plan)}; "
        f"always roll {plan.always_roll_J / 1e3:.2f} kJ, always fly {plan.always_fly_J / 1e3:.2f} kJ"
    )
    return CommandResult("route", "planner", True, mavlink.MAV_RESULT_ACCEPTED, text)


def _step(
    name: str, command: str | None, until: str, timeout_s: float, retry_s: float = 0.0, *args: float,
    **kwargs: float,
) -> dict[str, Any]:  # fmt: skip
    """One ``[[step]]`` table of a mission file, as a dict (``mission_file.parse_steps``)."""
    step: dict[str, Any] = {"name": name, "until": until, "timeout_s": timeout_s}
    if command is not None:
        step.update(command=command, args=list(args), kwargs=kwargs)
    if retry_s:
        step["retry_s"] = retry_s
    return step


def _fly_run_steps(
    top: int, base: int, imu: int, n: float, e: float, d: float, v: float, fly_s: float, fl: FlightParams
) -> list[dict[str, Any]]:
    """The fly run's steps, the demo's (gcs/missions/titan_demo.toml): undock, both Cobots fly at
    ``v`` to the run's end (the top 1 m east of the base at n, e; at down d), the base lands, the
    top docks onto it."""
    arrived = (
        f"dist({top}, {n}, {e + 1.0}) < 0.5 and dist({base}, {n}, {e}) < 0.5"
        f" and speed({top}) < 0.3 and speed({base}) < 0.3"
    )
    single = f"config() == 'SINGLE_FLIGHT' and not docked({top}) and not docked({base})"
    docked = f"config() == 'DOCKED' and docked({top}) and docked({base})"
    up, down = f"alt({base}) > {fl.fly_alt_m - 0.5}", f"landed({base}) and disarmed({base})"
    head, rest = f"elapsed() > {fl.head_start_s}", f"elapsed() > {fl.rest_s} and config() == 'DOCKED'"
    to_end = "heads for the run's end"
    return [
        _step(f"undock: release the PEMs and lift Cobot {top} off", "undock", single, 90, 1.0),
        _step(f"Cobot {top} {to_end}", "goto", head, 10, 0.5, top, n, e + 1.0, d, speed_m_s=v),
        _step(f"arm Cobot {base}", "arm", f"armed({base})", 5, 0.5, base),
        _step(f"Cobot {base} takes off", "takeoff", up, 30, 0.0, base, alt_m=fl.fly_alt_m),
        _step(f"Cobot {base} {to_end}", "goto", arrived, fly_s, 0.5, base, n, e, d, speed_m_s=v),
        _step(f"Cobot {top} holds", "hold", f"mode({top}) == 'AUTO.LOITER'", 5, 0.0, top),
        _step("the base lands at the run's end", "land", down, 40, 0.0, base),
        _step(f"Cobot {top} docks onto Cobot {base}", "dock", docked, 120, 1.0, base=base, top=top, imu=imu),
        _step(f"the pair rests {fl.rest_s} s (the gyro bias at rest)", None, rest, 5),
    ]


def _fly_run(session: GcsSession, run: list[PlannedSegment], terrain: str, slope_deg: float) -> CommandResult:
    """Undock, both Cobots fly to the run's end (the top 1 m east of the base) at the run's planned
    speed, the base lands on it and the top docks onto the base: the demo's steps
    (gcs/missions/titan_demo.toml), flown as ``FlightParams`` says and the planner prices them."""
    from gcs.planner.plan import FlightParams
    from sitl_models.api import terrain_by_name

    from .mission_file import Mission, parse_steps, run_mission

    with session.locked():
        comp = session.fleet.companion
        ids = (comp.top_sysid, comp.base_sysid, comp.imu_sysid) if comp is not None else (0, 0, 0)
    top, base, imu = ids
    if not (top and base):
        return refused("go", "planner", "the companion has not said which Cobot is the top and the base")
    n, e = run[-1].end_ne
    ground = terrain_by_name(terrain, slope_deg)
    fl = FlightParams()
    d = -(ground.height_m(n, e) + fl.fly_alt_m)
    distance = sum(s.distance_m for s in run)
    speed = sum(s.speed_m_s * s.distance_m for s in run) / max(distance, 1e-9)  # as planned
    fly_s = 60.0 + 3.0 * distance
    steps = parse_steps(_fly_run_steps(top, base, imu, n, e, d, round(speed, 3), fly_s, fl), "go")
    result = run_mission(session, Mission("go: fly run", steps))
    failed = [r for r in result.steps if not r.ok]
    if failed or not result.ok:
        why = failed[0].line() if failed else "stopped before its end"
        return CommandResult("go", "planner", False, mavlink.MAV_RESULT_FAILED, f"fly run: {why}")
    return CommandResult("go", "planner", True, mavlink.MAV_RESULT_ACCEPTED, f"flew {distance:.0f} m")


def _roll_run(session: GcsSession, run: list[PlannedSegment], radius_m: float) -> CommandResult:
    """One ROLL_DISTANCE along the pair's axis, then wait (vehicle time) until it is DOCKED again."""
    from gcs.planner.replan import roll_command, rolling_direction_ne

    from .pair_commands import roll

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
        distance_m, rate = roll_command(run, rolling_direction_ne(q), radius_m, cap)
    except ValueError as exc:
        return refused("go", "planner", str(exc))
    res = roll(session, "distance", distance_m, rate)
    if not res.accepted:
        return res
    docked = mavlink.SHAPESHIFTER_CONFIG_DOCKED

    def rolled(f: Fleet) -> bool:
        c = f.companion
        return c is not None and c.configuration == docked

    session.wait_until(lambda f: not rolled(f), 5.0)  # ROLLING: the command was taken
    budget_s = 30.0 + 2.0 * abs(distance_m) / max(rate * radius_m, 1e-3)
    if not session.wait_until(rolled, budget_s):
        return CommandResult(
            "go", "planner", False, mavlink.MAV_RESULT_FAILED, f"{res.name}: not done in {budget_s:.0f} s"
        )
    return res


@register(
    "go",
    "carry out the route in force: roll runs along the pair's axis, fly runs by undocking",
    False,
    Param("run", int, 0, "only this run (1-based) of the plan as 'route' made it; 0: all, as replanned"),
)
def go(session: GcsSession, run: int = 0) -> CommandResult:
    from gcs.planner.replan import mode_runs

    held = _ROUTES.get(session)
    if held is None:
        return refused("go", "planner", "no route: plan one with 'route N E' first")
    watch, radius_m, planned = held
    if run > 0:  # one run of the plan as made (a mission file runs each as a phase of its own)
        all_runs = mode_runs(planned)
        if run > len(all_runs):
            return refused("go", "planner", f"the route has {len(all_runs)} runs, not {run}")
        runs, plan, first = [all_runs[run - 1]], planned, run - 1
    else:
        plan = watch.plan  # the plan as it is now: a replan while this runs is for the next go
        runs, first = mode_runs(plan), 0
    done: list[str] = []
    for k, one in enumerate(runs):
        _draw_energy(session, plan, first + k)
        if one[0].mode == "roll":
            res = _roll_run(session, one, radius_m)
        else:
            res = _fly_run(session, one, watch.goal.terrain, watch.goal.slope_deg)
        if not res.accepted:
            so_far = f" (done: {', '.join(done)})" if done else ""
            return CommandResult(
                "go", res.target, False, res.result, f"{res.reason or res.result_name}{so_far}"
            )
        done.append(res.name if one[0].mode == "roll" else res.reason)
    return CommandResult("go", "planner", True, mavlink.MAV_RESULT_ACCEPTED, "; ".join(done))
