"""The mission report (pure): per-phase records in, ``mission_report.json`` and ``.md`` out.

A :class:`PhaseRecord` holds what the demo measured over one phase: vehicle-time duration, and per
Cobot the path flown or rolled (3-D, from LOCAL/GLOBAL position telemetry), the straight-line
displacement, the energy drawn (difference of SHAPESHIFTER_ENERGY_STATUS ``energy_used``: the
SITL's power model, ``physics/power.py``) and the battery at the end; a phase that failed carries
the reason. :func:`build_report` derives the headline figures:

* energy per metre **rolling**, per Cobot: (E_1 + E_2) / 2 / d_roll, with d_roll the displacement of
  the pair's axis (the mean of both Cobots' positions: their centres of mass sit symmetrically
  about the axis, so the mean does not wobble as the cylinder turns);
* energy per metre **flying**, per Cobot: energy over path length in the flying phases, both Cobots
  pooled (sum of energies / sum of paths). Per Cobot so that both sides move the same mass: the
  rolling pair carries two Cobots per metre, a flying Cobot one;
* the rolled distance against the plan, both Cobots landed and disarmed at the end, docked (both
  report SHAPESHIFTER_DOCK_STATUS docked at the end of the dock phase) and undocked (neither does at
  the end of the undock phase), final battery per Cobot.

``model`` (optional) carries the analytic model's figures for the same speeds and slope (computed
by the caller with ``sitl_models.energy``) so the report can set them beside the measurement.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

Vec3 = tuple[float, float, float]
NAN3: Vec3 = (math.nan, math.nan, math.nan)
KINDS = ("fly", "dock", "roll", "undock", "other")
ROLL_TOLERANCE = 0.05  # rolled distance within 5 % of the plan


@dataclass(frozen=True, slots=True)
class CobotPhase:
    """One Cobot over one phase."""

    sysid: int
    distance_m: float  # 3-D path length
    displacement_m: float  # straight line, start to end (3-D)
    energy_J: float  # power-model energy drawn during the phase
    battery_start_pct: float
    battery_end_pct: float
    energy_remaining_J: float  # at the end
    start_ned_m: Vec3 = NAN3
    end_ned_m: Vec3 = NAN3
    docked_seen: bool = False  # reported docked at some sample of the phase
    docked_at_end: bool = False
    landed_at_end: bool = False
    armed_at_end: bool = False


@dataclass(frozen=True, slots=True)
class PhaseRecord:
    key: str  # survey, dock, roll, undock, return
    title: str
    kind: str  # one of KINDS: how the Cobots move (energy per metre uses fly and roll)
    ok: bool
    reason: str = ""  # why it failed, or "" when it did not
    ran: bool = True  # False: not reached (an earlier phase failed) or interrupted before it began
    t_start_s: float = math.nan  # vehicle time
    duration_s: float = 0.0  # vehicle time
    wall_s: float = 0.0
    cobots: tuple[CobotPhase, ...] = ()
    steps: tuple[str, ...] = ()  # one line per mission step
    pair_start_ned_m: Vec3 = NAN3  # mean of both Cobots' positions (the pair's axis when docked)
    pair_end_ned_m: Vec3 = NAN3
    companion_rolled_m: float = math.nan  # change of the companion's rolled distance (gyro odometry)
    planned_distance_m: float = math.nan  # the roll's goal


@dataclass(frozen=True, slots=True)
class MissionMeta:
    mission: str
    world: str
    terrain: str
    seed: int
    roll_distance_m: float
    roll_rate_rad_s: float
    started_utc: str
    wall_s: float
    vehicle_s: float
    outputs: Mapping[str, str] = field(default_factory=dict)
    processes: Mapping[str, Any] = field(default_factory=dict)  # exit codes, SITL loop counters
    interrupted: bool = False  # a stop signal (or the watchdog) ended it before its end
    stop_reason: str = ""  # why it stopped before its end: the first signal, the watchdog, a failure
    signals: tuple[str, ...] = ()  # every stop signal received, in order (later ones: in the clean-up)
    exit_code: int = 0  # the demo's exit code (docs/demo.md)
    cleanup_errors: tuple[str, ...] = ()  # clean-up steps that raised (the rest still ran)


def _dist(a: Vec3, b: Vec3) -> float:
    return math.dist(a, b)


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


def pair_displacement_m(rec: PhaseRecord) -> float:
    return _dist(rec.pair_start_ned_m, rec.pair_end_ned_m)


def slope_deg(start: Vec3, end: Vec3) -> float:
    """Mean slope along start -> end (NED: rising when down decreases), degrees; NaN if no motion."""
    horizontal = math.hypot(end[0] - start[0], end[1] - start[1])
    if not horizontal > 0.0:
        return math.nan
    return math.degrees(math.atan2(-(end[2] - start[2]), horizontal))


def _per_metre(energy_J: float, distance_m: float) -> float:
    return energy_J / distance_m if distance_m > 0.0 and math.isfinite(energy_J) else math.nan


def rolling_J_per_m_per_cobot(rec: PhaseRecord) -> float:
    e = sum(c.energy_J for c in rec.cobots)
    n = len(rec.cobots)
    return _per_metre(e / n, pair_displacement_m(rec)) if n else math.nan


def flying_J_per_m_per_cobot(phases: Sequence[PhaseRecord]) -> float:
    fly = [c for p in phases if p.kind == "fly" and p.ran for c in p.cobots]
    return _per_metre(sum(c.energy_J for c in fly), sum(c.distance_m for c in fly))


def _find(phases: Sequence[PhaseRecord], kind: str) -> PhaseRecord | None:
    for p in phases:
        if p.kind == kind and p.ran:
            return p
    return None


def summarise(phases: Sequence[PhaseRecord], roll_plan_m: float) -> dict[str, Any]:
    """The headline figures and the mission's invariants."""
    roll = _find(phases, "roll")
    dock = _find(phases, "dock")
    undock = _find(phases, "undock")
    last = phases[-1] if phases else None
    rolled = pair_displacement_m(roll) if roll is not None else math.nan
    err = abs(rolled - roll_plan_m) / roll_plan_m if roll_plan_m > 0 else math.nan
    roll_jpm = rolling_J_per_m_per_cobot(roll) if roll is not None else math.nan
    fly_jpm = flying_J_per_m_per_cobot(phases)
    both_landed = bool(
        last is not None
        and last.ran
        and last.cobots
        and all(c.landed_at_end and not c.armed_at_end for c in last.cobots)
    )
    docked = bool(dock is not None and dock.ok and dock.cobots and all(c.docked_at_end for c in dock.cobots))
    undocked = bool(
        undock is not None and undock.ok and undock.cobots and not any(c.docked_at_end for c in undock.cobots)
    )
    final_battery: dict[str, float | None] = {}
    for p in phases:
        if p.ran:
            for c in p.cobots:
                final_battery[str(c.sysid)] = _finite(c.battery_end_pct)
    roll_speed = math.nan
    if roll is not None and roll.duration_s > 0 and math.isfinite(rolled):
        roll_speed = rolled / roll.duration_s
    return {
        "ok": bool(phases) and all(p.ok for p in phases),
        "phases_ok": sum(1 for p in phases if p.ok),
        "phases": len(phases),
        "both_landed": both_landed,
        "docked": docked,
        "undocked": undocked,
        "rolled_m": _finite(rolled),
        "roll_plan_m": roll_plan_m,
        "roll_error_fraction": _finite(err),
        "roll_within_tolerance": bool(math.isfinite(err) and err <= ROLL_TOLERANCE),
        "companion_rolled_m": _finite(roll.companion_rolled_m) if roll is not None else None,
        "roll_mean_speed_m_s": _finite(roll_speed),
        "roll_slope_deg": _finite(slope_deg(roll.pair_start_ned_m, roll.pair_end_ned_m)) if roll else None,
        "rolling_J_per_m_per_cobot": _finite(roll_jpm),
        "flying_J_per_m_per_cobot": _finite(fly_jpm),
        "rolling_over_flying": _finite(roll_jpm / fly_jpm) if fly_jpm > 0 else None,
        "rolling_cheaper": bool(math.isfinite(roll_jpm) and math.isfinite(fly_jpm) and roll_jpm < fly_jpm),
        "final_battery_pct": final_battery,
    }


def _clean(x: Any) -> Any:
    """JSON without NaN (strict parsers refuse it): NaN/inf -> null, tuples -> lists."""
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    return x


def build_report(
    meta: MissionMeta,
    phases: Sequence[PhaseRecord],
    model: Mapping[str, Any] | None = None,
    route: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    out_phases = []
    for p in phases:
        d = asdict(p)
        d["pair_displacement_m"] = pair_displacement_m(p)
        for c in d["cobots"]:
            c["J_per_m"] = _per_metre(c["energy_J"], c["distance_m"])
        out_phases.append(d)
    report = {
        "meta": asdict(meta),
        "summary": summarise(phases, meta.roll_distance_m),
        "model": dict(model or {}),
        "phases": out_phases,
    }
    if route is not None:
        report["route"] = dict(route)
    cleaned: dict[str, Any] = _clean(report)
    return cleaned


def _f(x: Any, fmt: str = ".1f", unit: str = "") -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return f"{x:{fmt}}{unit}"


def _yes(flag: Any) -> str:
    return "yes" if flag else "**no**"


def _stopped(meta: Mapping[str, Any]) -> str:
    """' **Interrupted**: why (signals ...; exit code N).' or ''."""
    if not meta.get("interrupted"):
        return ""
    why = meta.get("stop_reason") or ""
    signals = meta.get("signals") or ()
    extra = [f"signals received: {', '.join(signals)}"] if signals else []
    if "exit_code" in meta:
        extra.append(f"exit code {meta['exit_code']}")
    return f" **Interrupted**{': ' + why if why else ''}{' (' + '; '.join(extra) + ')' if extra else ''}."


def render_markdown(report: Mapping[str, Any]) -> str:
    meta, s, model = report["meta"], report["summary"], report.get("model") or {}
    lines = [
        f"# Mission report: {meta['mission']}",
        "",
        f"{meta['world'].capitalize()}, terrain `{meta['terrain']}`, seed {meta['seed']}, started "
        f"{meta['started_utc']}. Wall time {_f(meta['wall_s'])} s for {_f(meta['vehicle_s'])} s of "
        f"vehicle time.{_stopped(meta)}",
        "",
        f"**{'Completed' if s['ok'] else 'FAILED'}**: {s['phases_ok']} of {s['phases']} phases ok.",
        "",
        "| invariant | value |",
        "|---|---|",
        f"| both Cobots landed and disarmed at the end | {_yes(s['both_landed'])} |",
        f"| docked (both report DOCK_STATUS docked) | {_yes(s['docked'])} |",
        f"| undocked (neither reports docked) | {_yes(s['undocked'])} |",
        f"| rolled (pair axis displacement) / plan | {_f(s['rolled_m'], '.2f')} m / "
        f"{_f(s['roll_plan_m'], '.1f')} m ({_f(_pct(s['roll_error_fraction']), '.1f')} % off; "
        f"within 5 %: {_yes(s['roll_within_tolerance'])}) |",
        f"| rolled (companion's odometry) | {_f(s['companion_rolled_m'], '.2f', ' m')} |",
        f"| mean roll speed, slope | {_f(s['roll_mean_speed_m_s'], '.3f', ' m/s')}, "
        f"{_f(s['roll_slope_deg'], '.2f', ' deg')} |",
        f"| energy per metre rolling, per Cobot | {_f(s['rolling_J_per_m_per_cobot'], '.2f', ' J/m')} |",
        f"| energy per metre flying, per Cobot | {_f(s['flying_J_per_m_per_cobot'], '.2f', ' J/m')} |",
        f"| rolling / flying | {_f(s['rolling_over_flying'], '.3f')} "
        f"(rolling cheaper: {_yes(s['rolling_cheaper'])}) |",
    ]
    for sysid, pct in sorted(s["final_battery_pct"].items()):
        lines.append(f"| final battery, Cobot {sysid} | {_f(pct, '.1f', ' %')} |")
    if model:
        lines += ["", "Analytic model (`sitl_models.energy`) at the measured speeds and slope:", ""]
        lines += [f"* {k}: {_f(v, '.3f') if isinstance(v, float) else v}" for k, v in model.items()]
    route = report.get("route")
    if route:
        lines += _route_lines(route)
    lines += [
        "",
        "## Phases",
        "",
        "| # | phase | result | vehicle s | Cobot | distance m | energy J | J/m | battery % |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for i, p in enumerate(report["phases"], 1):
        result = "ok" if p["ok"] else ("not run" if not p["ran"] else "**FAILED**")
        first = True
        for c in p["cobots"] or [None]:
            head = f"| {i} | {p['title']} | {result} | {_f(p['duration_s'])} |" if first else "| | | | |"
            first = False
            if c is None:
                lines.append(head + " | | | | |")
                continue
            lines.append(
                f"{head} {c['sysid']} | {_f(c['distance_m'], '.2f')} | {_f(c['energy_J'], '.1f')} | "
                f"{_f(c['J_per_m'], '.2f')} | {_f(c['battery_end_pct'], '.1f')} |"
            )
    failed = [p for p in report["phases"] if p["reason"]]
    if failed:
        lines += ["", "## Why", ""]
        lines += [f"* **{p['title']}**: {p['reason']}" for p in failed]
    lines += ["", "## Steps", ""]
    for p in report["phases"]:
        lines += [f"* {step}" for step in p["steps"]]
    outputs = meta.get("outputs") or {}
    if outputs:
        lines += ["", "## Files", ""]
        lines += [f"* {k}: `{v}`" for k, v in outputs.items()]
    return "\n".join(lines) + "\n"


def _route_lines(route: Mapping[str, Any]) -> list[str]:
    """The planned route: planned against measured energy per run, and the saving of the plan."""
    lines = [
        "",
        "## Planned route",
        "",
        f"Modes {' -> '.join(route['modes'])}; planned {_f(route['planned_J'], '.0f')} J, measured "
        f"{_f(route['measured_J'], '.0f')} J (both Cobots). The plan saves "
        f"{_f(_pct(route['saved_vs_always_roll_fraction']), '.1f')} % against always rolling "
        f"({_f(route['always_roll_J'], '.0f')} J) and "
        f"{_f(_pct(route['saved_vs_always_fly_fraction']), '.1f')} % "
        f"against always flying ({_f(route['always_fly_J'], '.0f')} J), the planner's totals.",
        "",
        "| run | mode | from N,E | to N,E | m | m/s | planned J | measured J | off | vehicle s (planned) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in route["runs"]:
        ok = "" if r["within_tolerance"] else " **!**"
        lines.append(
            f"| {r['run']} | {r['mode']} | {r['start_ne'][0]:.1f}, {r['start_ne'][1]:.1f} | "
            f"{r['end_ne'][0]:.1f}, {r['end_ne'][1]:.1f} | {_f(r['distance_m'])} | "
            f"{_f(r['speed_m_s'], '.2f')} | "
            f"{_f(r['planned_J'], '.0f')} | {_f(r['measured_J'], '.0f')} | "
            f"{_f(_pct(r['error_fraction']), '+.1f', ' %')}{ok} | {_f(r['vehicle_s'], '.0f')} "
            f"({_f(r['planned_s'], '.0f')}) |"
        )
    return lines


def _pct(fraction: Any) -> float | None:
    return fraction * 100.0 if isinstance(fraction, float) else None


def write_report(out_dir: Path, report: Mapping[str, Any]) -> tuple[Path, Path]:
    """``mission_report.json`` and ``mission_report.md`` in ``out_dir``; returns both paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    j = out_dir / "mission_report.json"
    m = out_dir / "mission_report.md"
    j.write_text(json.dumps(report, indent=2, allow_nan=False) + "\n", encoding="utf-8")
    m.write_text(render_markdown(report), encoding="utf-8")
    return j, m
