"""The GCS's rerun layout, written in code: on the left the status panels (each Cobot, the pair),
the map (top-down, north up) beside the 3D scene, both following the pair or the active Cobot
(``world/focus``), and the events (warnings and alarms, all events); tabs on the right: the state
lanes (mode, arming, configuration, phases) and the time series (rates against setpoints, motors,
power and battery, energy, flight, link), each tab headed by the mission's phases and the pair's
configuration on the same time axis. Series styles (names with units, colours) are
``series_style.py``'s."""

from __future__ import annotations

from collections.abc import Iterable

import rerun.blueprint as rrb

from . import entities as ent
from .columns import VEHICLE_TIME

TABS = ("States", "Rates", "Motors", "Power & battery", "Energy", "Flight", "Link")
_LINKED = rrb.TimeAxis(link="LinkToGlobal")  # every plot and band shows the same time range
_GRID = rrb.LineGrid3D(visible=True, spacing=10.0, stroke_width=1.0, color=(255, 255, 255, 70))
MAP_HEIGHT_M = 70.0  # the map's eye above its target: ~100 m across in a square view


LEGEND_CORNER = "LeftTop"  # where a rising or zero-centred curve rarely is


def _plot(name: str, contents: Iterable[str], legend: bool = True) -> rrb.TimeSeriesView:
    """A time series view; ``legend=False`` for a plot of one series, whose title names it with
    its unit (a legend in the plot would only cover its data). With several series the legend
    sits in the top left corner, which the rising curves (energy, packets lost, distance) and
    those around zero (rates) leave free most often; rerun 0.41 has no legend outside a plot."""
    return rrb.TimeSeriesView(
        name=name,
        origin="/",
        contents=[f"+ /{c}" for c in contents],
        axis_x=_LINKED,
        plot_legend=rrb.PlotLegend(corner=LEGEND_CORNER) if legend else rrb.PlotLegend(visible=False),
    )


def _per_cobot(
    sysids: list[int], title: str, names: Iterable[str], legend: bool = True
) -> list[rrb.TimeSeriesView]:
    names = list(names)
    return [_plot(f"Cobot {s}: {title}", [ent.series(s, n) for n in names], legend) for s in sysids]


def _row(sysids: list[int], title: str, names: Iterable[str], legend: bool = True) -> rrb.Horizontal:
    """One quantity, a plot per Cobot side by side."""
    return rrb.Horizontal(*_per_cobot(sysids, title, names, legend))


def _phases() -> rrb.StateTimelineView:
    """The mission's phases and steps and the pair's configuration: the time axis' markers."""
    return rrb.StateTimelineView(
        name="Mission phase, pair configuration",
        origin="/",
        contents=[f"+ /{ent.STATE}/mission/**", f"+ /{ent.state('pair', 'configuration')}"],
        time_view=_LINKED,
    )


def _tab(name: str, *views: rrb.View | rrb.Container) -> rrb.Vertical:
    return rrb.Vertical(_phases(), *views, row_shares=[0.6] + [2.0] * len(views), name=name)


def scene_views() -> rrb.Horizontal:
    """The map (top-down, north up, east right) and the 3D scene, both tracking ``world/focus``."""
    return rrb.Horizontal(
        rrb.Spatial3DView(
            name="Map (top-down, north up, grid 10 m)",
            origin=ent.WORLD,
            line_grid=_GRID,
            # NED: up is -z. From above the target, screen-up the north (x), so east (y) is right.
            eye_controls=rrb.EyeControls3D(
                position=[0.0, 0.0, -MAP_HEIGHT_M],
                look_target=[0.0, 0.0, 0.0],
                eye_up=[1.0, 0.0, 0.0],
                tracking_entity=ent.FOCUS,
            ),
        ),
        rrb.Spatial3DView(
            name="3D scene (grid 10 m)",
            origin=ent.WORLD,
            line_grid=_GRID,
            eye_controls=rrb.EyeControls3D(
                position=[-9.0, -6.0, -7.0],
                look_target=[0.0, 0.0, 0.0],
                eye_up=[0.0, 0.0, -1.0],
                tracking_entity=ent.FOCUS,
            ),
        ),
    )


def build_blueprint(
    sysids: Iterable[int], companions: Iterable[int] = (191,), active_tab: str | None = None
) -> rrb.Blueprint:
    """Layout for the Cobots ``sysids`` and the companions' sysids (re-sent when a new one
    appears); ``active_tab`` one of ``TABS`` (the States tab by default)."""
    ids = sorted(set(sysids)) or [1, 2]
    rates = _tab(
        "Rates",
        _plot("Pair body rate vs setpoint, frame P [rad/s]", [ent.PAIR_OMEGA, ent.PAIR_OMEGA_SETPOINT]),
        _row(ids, "body rate vs PX4 setpoint, FRD [rad/s]", ["rates", "rates_setpoint"]),
        _row(ids, "IMU gyro, FRD [rad/s]", ["gyro"]),
    )
    motors = _tab("Motors", *_per_cobot(ids, "rotor speed, measured vs command [rad/s]", ["motors/**"]))
    power = _tab(
        "Power & battery",
        _row(ids, "power, measured vs analytic model [W]", ["power_W", "model_power_W"]),
        _row(ids, "battery [%]", ["battery/remaining_pct"], legend=False),
        _row(ids, "battery [V]", ["battery/voltage_V"], legend=False),
    )
    energy = _tab(
        "Energy",
        _row(ids, "energy used, measured vs analytic model [J]", ["energy/**"]),
        _plot(
            "Route: planned vs measured energy, both Cobots [J]", [ent.ROUTE_PLANNED_J, ent.ROUTE_MEASURED_J]
        ),
        _plot("Pair: rolled distance since docking [m]", [ent.PAIR_ROLLED], legend=False),
    )
    systems = [*ids, *sorted(set(companions))]
    link = _tab(
        "Link",
        _plot("Messages received [msg/s]", [ent.link(s, "rate_hz") for s in ids]),
        _plot(
            "Lost packets, rejected frames [count]",
            [*(ent.link(s, "lost") for s in ids), ent.LINK_REJECTED],
        ),
        _plot("Heartbeat age [s]", [ent.link(s, "heartbeat_age_s") for s in systems]),
    )
    flight = _tab(
        "Flight",
        _row(ids, "altitude [m]", ["altitude_m"], legend=False),
        _row(ids, "speed [m/s]", ["speed_m_s"], legend=False),  # horizontal
        _row(ids, "mission item", ["mission/current_seq"], legend=False),  # MISSION_CURRENT's seq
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
    left = rrb.Vertical(status, scene_views(), events, row_shares=[1.3, 3, 1.4])
    states = rrb.Vertical(
        rrb.StateTimelineView(
            name="Mode, arming, landed state, configuration, mission phase",
            origin=ent.STATE,
            time_view=_LINKED,
        ),
        name="States",
    )
    if active_tab is not None and active_tab not in TABS:
        raise ValueError(f"no tab {active_tab!r}: the tabs are {', '.join(TABS)}")
    index = None if active_tab is None else TABS.index(active_tab)  # rerun 0.41 finds views by name only
    right = rrb.Tabs(states, rates, motors, power, energy, flight, link, active_tab=index)
    return rrb.Blueprint(
        rrb.Horizontal(left, right, column_shares=[3, 2]),
        rrb.TimePanel(timeline=VEHICLE_TIME, state="collapsed", play_state="following"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.BlueprintPanel(state="collapsed"),
        auto_views=False,
        collapse_panels=False,
    )
