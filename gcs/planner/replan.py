"""Replanning on the ground learnt while rolling (pure: no socket, no clock).

A :class:`RouteWatch` holds a goal (terrain, destination, the C_rr the operator assumed), the plan
made for it and the ground that plan assumed. Each C_rr the companion learns
(``gcs.fleet.ground_map.GroundPoint``) is compared with that ground where it was learnt; when
they differ by more than ``max(15 %, 0.005, 3 sigma)`` (the estimate's own accuracy bound, issue
15) and the pair has moved ``min_replan_m`` since the last plan, the leg from there to the goal is
planned again on the assumed ground overlaid with everything learnt: each estimate a disc of half
its window, the latest one a disc of ``persist_m`` (the ground is assumed to go on as it was just
found for that far; beyond it the assumed C_rr holds again). ``on_estimate`` returns a
:class:`Replanned` (why, the energy before and after) or None.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from sitl_models.api import CrrField, CrrPatch, EnergyModel, terrain_by_name

from .plan import Plan, PlannedSegment, plan_route
from .route import split_route

if TYPE_CHECKING:
    from gcs.fleet.ground_map import GroundPoint


@dataclass(frozen=True, slots=True)
class RouteGoal:
    terrain: str
    to_ne: tuple[float, float]
    assumed: CrrField  # what the operator assumed (``--crr`` or a map)
    slope_deg: float = 5.0  # of the ``slope`` terrain
    max_time_s: float | None = None
    sample_m: float = 5.0
    max_segment_m: float = 100.0


@dataclass(frozen=True, slots=True)
class Replanned:
    why: str
    from_ne: tuple[float, float]
    old_energy_J: float  # of the old plan's remaining legs as it was made
    new_energy_J: float
    plan: Plan

    def line(self) -> str:
        modes = "/".join(dict.fromkeys(s.mode for s in self.plan.segments))
        flown = sum(s.distance_m for s in self.plan.segments if s.mode == "fly")
        return (
            f"replanned from ({self.from_ne[0]:.0f}, {self.from_ne[1]:.0f}): {self.why}; "
            f"{len(self.plan.segments)} segments ({modes}, {flown:.0f} m flown), "
            f"{self.new_energy_J / 1e3:.2f} kJ (was {self.old_energy_J / 1e3:.2f} kJ)"
        )


def _near_leg(p: GroundPoint, leg: tuple[tuple[float, float], tuple[float, float]], margin_m: float) -> bool:
    """Within ``margin_m`` of the segment from leg[0] to leg[1] (what is behind the start is not)."""
    (n0, e0), (n1, e1) = leg
    dn, de = n1 - n0, e1 - e0
    length2 = dn * dn + de * de
    t = 0.0 if length2 <= 0.0 else ((p.north_m - n0) * dn + (p.east_m - e0) * de) / length2
    t = min(max(t, 0.0), 1.0)
    return math.hypot(p.north_m - (n0 + t * dn), p.east_m - (e0 + t * de)) <= margin_m


def overlay(
    assumed: CrrField,
    learnt: Sequence[GroundPoint],
    persist_m: float = 25.0,
    min_radius_m: float = 1.0,
    leg: tuple[tuple[float, float], tuple[float, float]] | None = None,
) -> CrrField:
    """The assumed ground with the learnt estimates laid on it (module doc); newest wins. With
    ``leg``, only the estimates whose disc can touch it (the track behind the pair mostly cannot),
    so that a replan on a long roll stays cheap."""
    patches = list(assumed.patches)
    last = len(learnt) - 1
    for k, p in enumerate(learnt):
        r = persist_m if k == last else max(0.5 * p.distance_m, min_radius_m)
        if leg is not None and k != last and not _near_leg(p, leg, r):
            continue
        patches.append(CrrPatch(p.north_m, p.east_m, r, min(max(p.crr, 0.0), 1.0)))
    return CrrField(assumed.background_crr, tuple(patches))


def disagreement(
    ground: CrrField, p: GroundPoint, rel: float = 0.15, abs_crr: float = 0.005, n_sigma: float = 3.0
) -> str | None:
    """Why the learnt ``p`` contradicts ``ground`` where it was learnt, or None."""
    assumed = ground.crr_at(p.north_m, p.east_m)
    tol = max(rel * assumed, abs_crr, n_sigma * p.crr_sigma)
    if abs(p.crr - assumed) <= tol:
        return None
    where = f"({p.north_m:.0f}, {p.east_m:.0f})"
    return f"learnt C_rr {p.crr:.3f} +- {p.crr_sigma:.3f} at {where}, assumed {assumed:.3f}"


def make_plan(model: EnergyModel, goal: RouteGoal, ground: CrrField, from_ne: tuple[float, float]) -> Plan:
    """The plan from ``from_ne`` to the goal on ``ground`` (docked at the start: ``roll``)."""
    terrain = terrain_by_name(goal.terrain, goal.slope_deg)
    segs = split_route(terrain, ground, from_ne, goal.to_ne, goal.sample_m, goal.max_segment_m)
    return plan_route(model, segs, "roll", goal.max_time_s)


def rolling_direction_ne(q_base_ned_frd: tuple[float, float, float, float]) -> tuple[float, float]:
    """Where a positive omega_y rolls the pair (unit N, E): e = y_P x n_up, y_P the base's FRD y
    (the base's FRD is P) in NED, as the SITL's no-slip rolling moves it (``physics/rolling.py``)."""
    w, x, y, z = q_base_ned_frd
    y_n, y_e = 2.0 * (x * y - w * z), 1.0 - 2.0 * (x * x + z * z)  # R (0, 1, 0), horizontal part
    norm = math.hypot(y_n, y_e)
    if norm < 1e-6:
        raise ValueError("the pair's axis is vertical: it is not on its side")
    return (-y_e / norm, y_n / norm)


def roll_command(
    segments: Sequence[PlannedSegment],
    e_ne: tuple[float, float],
    radius_m: float,
    max_rate_rad_s: float,
    max_misalignment_deg: float = 10.0,
) -> tuple[float, float]:
    """(distance along +x_P, rate) of the one ROLL_DISTANCE that rolls a run of segments: its
    whole length at the distance-weighted mean of their speeds (capped at ``max_rate_rad_s``).
    ``ValueError`` says why it cannot: a flown segment among them, or a run the pair's axis does
    not point along (the cylinder cannot turn on the spot)."""
    if not segments:
        raise ValueError("nothing to roll")
    if any(s.mode != "roll" for s in segments):
        raise ValueError("a flown segment cannot be rolled")
    (n0, e0), (n1, e1) = segments[0].start_ne, segments[-1].end_ne
    leg = math.hypot(n1 - n0, e1 - e0)
    if leg <= 0.0:
        raise ValueError("the run has no length")
    cos = ((n1 - n0) * e_ne[0] + (e1 - e0) * e_ne[1]) / leg
    if abs(cos) < math.cos(math.radians(max_misalignment_deg)):
        heading = math.degrees(math.atan2(e_ne[1], e_ne[0])) % 180.0
        bearing = math.degrees(math.atan2(e1 - e0, n1 - n0)) % 360.0
        axis = f"{heading:.0f} / {heading + 180.0:.0f} deg"
        raise ValueError(f"the pair rolls along {axis} and the route heads {bearing:.0f} deg: it cannot turn")
    distance = sum(s.distance_m for s in segments)
    speed = sum(s.speed_m_s * s.distance_m for s in segments) / distance
    rate = min(speed / radius_m, max_rate_rad_s)
    return (math.copysign(distance, cos), rate)


def mode_runs(plan: Plan) -> list[list[PlannedSegment]]:
    """The plan's segments in runs of one mode (each run: one roll, or one undock-fly-dock)."""
    runs: list[list[PlannedSegment]] = []
    for s in plan.segments:
        if runs and runs[-1][0].mode == s.mode:
            runs[-1].append(s)
        else:
            runs.append([s])
    return runs


OPENS_A_RUN = ("start", "undock")  # transition kinds at a run's first segment; "stop", "dock" close it


def run_timelines(plan: Plan) -> list[list[tuple[float, float]]]:
    """Per run of ``mode_runs``: its planned cumulative (time s, energy J) from the run's start,
    through what opens it (a roll's start ramp, a flight's undock), its segments and what closes
    it (the stop ramp, the dock), one point at the start and after each of those."""
    out: list[list[tuple[float, float]]] = []
    first = 0
    for run in mode_runs(plan):
        last = first + len(run) - 1
        opening = [t for b, t in plan.transitions if b == first and t.kind in OPENS_A_RUN]
        closing = [t for b, t in plan.transitions if b == last + 1 and t.kind not in OPENS_A_RUN]
        steps = [(t.time_s, t.energy_J) for t in opening]
        steps += [(s.time_s, s.energy_J) for s in run]
        steps += [(t.time_s, t.energy_J) for t in closing]
        t_s, e_J = 0.0, 0.0
        points = [(0.0, 0.0)]
        for dt, de in steps:
            t_s, e_J = t_s + dt, e_J + de
            points.append((t_s, e_J))
        out.append(points)
        first = last + 1
    return out


class RouteWatch:
    """The plan in force and when to make it again (module doc)."""

    def __init__(
        self,
        model: EnergyModel,
        goal: RouteGoal,
        from_ne: tuple[float, float],
        min_replan_m: float = 5.0,
        persist_m: float = 25.0,
    ) -> None:
        self.model = model
        self.goal = goal
        self.min_replan_m = min_replan_m
        self.persist_m = persist_m
        self.ground = goal.assumed
        self.plan = make_plan(model, goal, self.ground, from_ne)
        self.planned_from = from_ne
        self.replans = 0

    def on_estimate(self, p: GroundPoint, learnt: Sequence[GroundPoint]) -> Replanned | None:
        why = disagreement(self.ground, p)
        if why is None:
            return None
        here = (p.north_m, p.east_m)
        if self.replans and math.dist(here, self.planned_from) < self.min_replan_m:
            return None
        if math.dist(here, self.goal.to_ne) < self.goal.sample_m:
            return None  # there: nothing left to plan
        ground = overlay(self.goal.assumed, learnt, self.persist_m, leg=(here, self.goal.to_ne))
        old = self.plan.total_energy_J
        plan = make_plan(self.model, self.goal, ground, here)
        self.plan, self.ground, self.planned_from = plan, ground, here
        self.replans += 1
        return Replanned(why, here, old, plan.total_energy_J, plan)
