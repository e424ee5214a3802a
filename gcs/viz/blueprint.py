"""The GCS's rerun layout, written in code: on the left the status panels (each Cobot, the pair),
the 3D scene and the events (warnings and alarms, all events); tabs on the right: the state lanes
(mode, arming, configuration, phases) and the time series (rates against setpoints, motors, power
and battery, energy, flight, link)."""

from __future__ import annotations

from collections.abc import Iterable

import rerun.blueprint as rrb

from . import entities as ent
from .columns import VEHICLE_TIME


def _per_cobot(sysids: list[int], title: str, names: Iterable[str]) -> list[rrb.TimeSeriesView]:
    names = list(names)
    return [
        rrb.TimeSeriesView(
            name=f"Cobot {s}: {title}",
            origin="/",
            contents=[f"+ /{ent.series(s, n)}" for n in names],
        )
        for s in sysids
    ]


def build_blueprint(sysids: Iterable[int], companions: Iterable[int] = (191,)) -> rrb.Blueprint:
    """Layout for the Cobots ``sysids`` and the companions' sysids (re-sent when a new one appears)."""
    ids = sorted(set(sysids)) or [1, 2]
    rates = rrb.Vertical(
        rrb.TimeSeriesView(
            name="Pair body rate vs setpoint (frame P)",
            origin="/",
            contents=[f"+ /{ent.PAIR_OMEGA}", f"+ /{ent.PAIR_OMEGA_SETPOINT}"],
        ),
        *_per_cobot(ids, "body rates vs setpoint (FRD)", ["rates", "rates_setpoint", "gyro"]),
        name="Rates",
    )
    motors = rrb.Vertical(*_per_cobot(ids, "rotor speeds [rad/s]", ["motors/**"]), name="Motors")
    power = rrb.Vertical(
        *_per_cobot(ids, "power [W]: measured vs analytic model", ["power_W", "model_power_W"]),
        *_per_cobot(ids, "battery", ["battery/**"]),
        name="Power & battery",
    )
    energy = rrb.Vertical(
        *_per_cobot(ids, "energy used [J]: measured vs analytic model", ["energy/**"]),
        rrb.TimeSeriesView(name="Rolled distance [m]", origin="/", contents=[f"+ /{ent.PAIR_ROLLED}"]),
        name="Energy",
    )
    systems = [*ids, *sorted(set(companions))]
    link = rrb.Vertical(
        rrb.TimeSeriesView(
            name="Messages/s", origin="/", contents=[f"+ /{ent.link(s, 'rate_hz')}" for s in ids]
        ),
        rrb.TimeSeriesView(
            name="Lost packets, rejected frames",
            origin="/",
            contents=[f"+ /{ent.link(s, 'lost')}" for s in ids] + [f"+ /{ent.LINK_REJECTED}"],
        ),
        rrb.TimeSeriesView(
            name="Heartbeat age [s]",
            origin="/",
            contents=[f"+ /{ent.link(s, 'heartbeat_age_s')}" for s in systems],
        ),
        name="Link",
    )
    flight = rrb.Vertical(
        *_per_cobot(ids, "altitude [m] and speed [m/s]", ["altitude_m", "speed_m_s"]),
        *_per_cobot(ids, "mission item flown (MISSION_CURRENT)", ["mission/current_seq"]),
        name="Flight",
    )
    status = rrb.Horizontal(
        *[rrb.TextDocumentView(name=f"Cobot {s}", origin=ent.status(f"cobot/{s}")) for s in ids],
        rrb.TextDocumentView(name="Pair", origin=ent.status("pair")),
    )
    columns = rrb.TextLogColumns(text_log_columns=["loglevel", "body"])
    events = rrb.Tabs(
        rrb.TextLogView(
            name="Warnings and alarms",
            origin=ent.EVENTS,
            columns=columns,
            rows=rrb.TextLogRows(filter_by_log_level=["WARN", "ERROR", "CRITICAL"]),
        ),
        rrb.TextLogView(name="All events", origin=ent.EVENTS, columns=columns),
    )
    left = rrb.Vertical(
        status,
        rrb.Spatial3DView(
            name="Titan scene",
            origin=ent.WORLD,
            # NED: up is -z. Start near the Home-base, looking over where the Cobots fly and roll.
            eye_controls=rrb.EyeControls3D(
                position=[-8.0, -8.0, -9.0], look_target=[4.0, 4.0, -1.0], eye_up=[0.0, 0.0, -1.0]
            ),
        ),
        events,
        row_shares=[1.3, 3, 1.4],
    )
    states = rrb.Vertical(
        rrb.StateTimelineView(
            name="Mode, arming, landed state, configuration, mission phase",
            origin=ent.STATE,
        ),
        name="States",
    )
    right = rrb.Tabs(states, rates, motors, power, energy, flight, link)
    return rrb.Blueprint(
        rrb.Horizontal(left, right, column_shares=[3, 2]),
        rrb.TimePanel(timeline=VEHICLE_TIME, state="collapsed", play_state="following"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.BlueprintPanel(state="collapsed"),
        auto_views=False,
        collapse_panels=False,
    )
