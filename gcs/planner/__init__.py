"""Roll-or-fly route planning (``shapeshifter plan``, docs/planner.md).

``route`` cuts a straight leg into segments of near-constant along-track slope and C_rr; ``plan``
prices each segment in both modes with the energy model (``sitl_models.energy``), adds the dock and
undock transitions, and picks modes and speeds by a dynamic program; ``cli`` is the subcommand.
"""

from __future__ import annotations

from .plan import Plan, PlanError, PlannedSegment, plan_route, transition_costs
from .route import RouteSegment, split_route

__all__ = [
    "Plan",
    "PlanError",
    "PlannedSegment",
    "RouteSegment",
    "plan_route",
    "split_route",
    "transition_costs",
]
