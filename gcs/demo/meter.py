"""Measure a mission phase by phase from the GCS's fleet state (a sampler thread, no extra link).

:class:`PhaseMeter` reads the fleet of a running :class:`~gcs.session.session.GcsSession` every
``period_s`` of wall time (under the session's lock) and keeps, per Cobot, the path length since
the phase began. The path is measured against an anchor: it grows by |p - anchor| and the anchor
moves to p only once the Cobot is ``step_m`` away from it, so the ~1 cm position noise of a
Cobot at rest adds nothing while a moving Cobot's path is followed to within a chord of ``step_m``.
Energy is the difference of SHAPESHIFTER_ENERGY_STATUS ``energy_used`` (the SITL's power model)
between the phase's ends, or of BATTERY_STATUS ``energy_consumed`` when the former is missing; the
battery is ``energy_remaining / (energy_used + energy_remaining)`` of ENERGY_STATUS when known (the
whole-percent ``battery_remaining`` otherwise).
``finish`` returns a :class:`~gcs.demo.report.PhaseRecord`.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass

from gcs.fleet.fleet import Fleet
from gcs.session.session import GcsSession

from .report import NAN3, CobotPhase, PhaseRecord, Vec3


@dataclass(frozen=True, slots=True)
class CobotReading:
    p_ned_m: Vec3
    energy_used_J: float
    energy_remaining_J: float
    battery_pct: float
    docked: bool
    landed: bool
    armed: bool


def _finite3(p: Vec3) -> bool:
    return all(math.isfinite(x) for x in p)


def read_cobot(fleet: Fleet, sysid: int) -> CobotReading | None:
    c = fleet.cobots.get(sysid)
    if c is None:
        return None
    used = c.energy_used_J if math.isfinite(c.energy_used_J) else c.battery_energy_J
    pct = c.battery_remaining_pct  # whole percent (SYS_STATUS / BATTERY_STATUS)
    total = c.energy_used_J + c.energy_remaining_J
    if math.isfinite(total) and total > 0.0:
        pct = 100.0 * c.energy_remaining_J / total  # the power model's finer figure
    return CobotReading(
        c.p_world_ned_m,
        used,
        c.energy_remaining_J,
        pct,
        c.dock.docked,
        c.on_ground,
        c.armed,
    )


class _Path:
    __slots__ = ("anchor", "length_m", "step_m")

    def __init__(self, step_m: float) -> None:
        self.step_m = step_m
        self.anchor: Vec3 | None = None
        self.length_m = 0.0

    def add(self, p: Vec3) -> None:
        if not _finite3(p):
            return
        if self.anchor is None:
            self.anchor = p
            return
        d = math.dist(p, self.anchor)
        if d >= self.step_m:
            self.length_m += d
            self.anchor = p


class _Phase:
    def __init__(self, key: str, t0_s: float, wall0_s: float, start: dict[int, CobotReading | None]) -> None:
        self.key = key
        self.t0_s = t0_s
        self.wall0_s = wall0_s
        self.start = start
        self.paths: dict[int, _Path] = {}
        self.docked_seen: dict[int, bool] = {}
        self.rolled0_m = math.nan


class PhaseMeter:
    def __init__(
        self, session: GcsSession, sysids: Sequence[int] = (1, 2), period_s: float = 0.05, step_m: float = 0.1
    ) -> None:
        self.session = session
        self.sysids = tuple(sysids)
        self.period_s = period_s
        self.step_m = step_m
        self._phase: _Phase | None = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.samples = 0

    # -- sampling --------------------------------------------------------------------------

    def start(self) -> PhaseMeter:
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="demo-meter", daemon=True)
            self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None

    def _run(self) -> None:
        while not self._stop.wait(self.period_s):
            self.sample()

    def _read_all(self) -> tuple[float, dict[int, CobotReading | None], float]:
        with self.session.locked():
            fleet = self.session.fleet
            comp = fleet.companion
            rolled = comp.rolled_distance_m if comp is not None and comp.seen_configuration else math.nan
            return fleet.t_vehicle_s, {s: read_cobot(fleet, s) for s in self.sysids}, rolled

    def sample(self) -> None:
        """One reading of every Cobot into the current phase's paths (the thread calls this)."""
        _, readings, _ = self._read_all()
        with self._lock:
            ph = self._phase
            if ph is None:
                return
            self.samples += 1
            for sysid, r in readings.items():
                if r is None:
                    continue
                ph.paths.setdefault(sysid, _Path(self.step_m)).add(r.p_ned_m)
                if r.docked:
                    ph.docked_seen[sysid] = True

    # -- phases ----------------------------------------------------------------------------

    def begin(self, key: str) -> None:
        t, readings, rolled = self._read_all()
        ph = _Phase(key, t, time.monotonic(), readings)
        ph.rolled0_m = rolled
        for sysid, r in readings.items():
            p = _Path(self.step_m)
            if r is not None:
                p.add(r.p_ned_m)
                ph.docked_seen[sysid] = r.docked
            ph.paths[sysid] = p
        with self._lock:
            self._phase = ph

    def finish(
        self,
        title: str,
        kind: str,
        ok: bool,
        reason: str = "",
        steps: Sequence[str] = (),
        planned_distance_m: float = math.nan,
    ) -> PhaseRecord:
        """Close the current phase (``begin`` must have been called) and return its record."""
        self.sample()
        t, readings, rolled = self._read_all()
        with self._lock:
            ph = self._phase
            self._phase = None
        if ph is None:
            raise RuntimeError("PhaseMeter.finish without begin")
        for sysid, r in readings.items():  # the last position closes the path exactly
            if r is not None and sysid in ph.paths and ph.paths[sysid].anchor is not None:
                path = ph.paths[sysid]
                assert path.anchor is not None
                if _finite3(r.p_ned_m):
                    path.length_m += math.dist(r.p_ned_m, path.anchor)
                    path.anchor = r.p_ned_m
        cobots = []
        for sysid in self.sysids:
            a, b = ph.start.get(sysid), readings.get(sysid)
            if b is None:
                continue
            start = a.p_ned_m if a is not None else NAN3
            energy = b.energy_used_J - a.energy_used_J if a is not None else math.nan
            cobots.append(
                CobotPhase(
                    sysid=sysid,
                    distance_m=ph.paths[sysid].length_m if sysid in ph.paths else math.nan,
                    displacement_m=math.dist(start, b.p_ned_m),
                    energy_J=energy,
                    battery_start_pct=a.battery_pct if a is not None else math.nan,
                    battery_end_pct=b.battery_pct,
                    energy_remaining_J=b.energy_remaining_J,
                    start_ned_m=start,
                    end_ned_m=b.p_ned_m,
                    docked_seen=ph.docked_seen.get(sysid, False) or b.docked,
                    docked_at_end=b.docked,
                    landed_at_end=b.landed,
                    armed_at_end=b.armed,
                )
            )
        return PhaseRecord(
            key=ph.key,
            title=title,
            kind=kind,
            ok=ok,
            reason=reason,
            t_start_s=ph.t0_s,
            duration_s=t - ph.t0_s,
            wall_s=time.monotonic() - ph.wall0_s,
            cobots=tuple(cobots),
            steps=tuple(steps),
            pair_start_ned_m=_mean([c.start_ned_m for c in cobots]),
            pair_end_ned_m=_mean([c.end_ned_m for c in cobots]),
            companion_rolled_m=rolled - ph.rolled0_m,
            planned_distance_m=planned_distance_m,
        )


def _mean(points: Sequence[Vec3]) -> Vec3:
    if not points:
        return NAN3
    n = len(points)
    return (
        sum(p[0] for p in points) / n,
        sum(p[1] for p in points) / n,
        sum(p[2] for p in points) / n,
    )
