"""A short scripted mission recorded by the GCS's own recorder, for the view's tests: two
synthetic Cobots (``gcs.synthetic``) fly their circles over the demo's terrain (the Sotra flank,
through ``sitl_models.api``), change mode, the companion docks and rolls them, the demo's phases
go by, and warnings and alarms are raised. Frames are real dialect frames decoded as the GCS
decodes them; no sockets, 25 Hz of state."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from companion.airframe import load_airframe
from gcs.app import GcsOptions, new_recorder
from gcs.fleet.events import Event, Kind, Level
from gcs.synthetic import SyntheticCobot
from mavlink_dialect import px4_modes
from mavlink_dialect.generated import shapeshifter as d
from mavlink_dialect.loader import new_codec

CFG = load_airframe("titan")
LOITER = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER)
TAKEOFF = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_TAKEOFF)
OFFBOARD = px4_modes.custom_mode(px4_modes.MAIN_OFFBOARD)
RECORDING_ID = "shapeshifter-mission-view"  # a viewer sent a blueprint for it shows this recording
T0_S, T_END_S, RATE_HZ = 10.0, 34.0, 25.0
# vehicle time -> what happens (Cobot modes, the pair's configuration, phases, events)
MODES = {10.0: TAKEOFF, 13.0: LOITER, 15.0: OFFBOARD}
ARM_2_S = 16.5  # Cobot 2 arms: the cameras follow it until the pair docks
CONFIGS = {
    16.0: d.SHAPESHIFTER_CONFIG_SINGLE_FLIGHT,
    19.0: d.SHAPESHIFTER_CONFIG_DOCKING,
    21.0: d.SHAPESHIFTER_CONFIG_DOCKED,
    23.0: d.SHAPESHIFTER_CONFIG_ROLLING,
    30.0: d.SHAPESHIFTER_CONFIG_DOCKED,
}
PHASES = {10.0: "take-off", 15.0: "fly", 19.0: "dock", 23.0: "roll", 30.0: "undock"}
EVENTS = {
    14.0: (Level.WARN, "battery 14 % below its reserve of 15 %"),
    24.0: (Level.ERROR, "roll refused: above the 4.00 limit"),
    26.0: (Level.CRITICAL, "link lost, no heartbeat for 3.5 s"),
}


@dataclass(frozen=True, slots=True)
class MissionRecording:
    rrd: Path
    events_logged: int
    marks: list[str]


def record_mission(path: Path, terrain: str = "sotra-flank") -> MissionRecording:
    """Write the scripted mission to ``path`` (FILE batching, compacted on close)."""
    opts = GcsOptions(save_rrd=path, cobots=(1, 2), terrain=terrain, tlog=None, recording_id=RECORDING_ID)
    recorder = new_recorder(CFG, opts)
    parser: Any = new_codec(255, 190)
    cobots = [SyntheticCobot(1, alt_m=3.0), SyntheticCobot(2, alt_m=2.0, radius_m=3.0)]
    cobots[1].armed = False
    comp: Any = new_codec(191, 191)
    config = -1
    n = round((T_END_S - T0_S) * RATE_HZ)
    for k in range(n + 1):
        t = T0_S + k / RATE_HZ
        frames: list[bytes] = []
        for key, mode in MODES.items():
            if abs(t - key) < 0.5 / RATE_HZ:
                for cb in cobots:
                    cb.custom_mode = mode
                frames += [cb.heartbeat() for cb in cobots]
        if abs(t - ARM_2_S) < 0.5 / RATE_HZ:
            cobots[1].armed = True
            frames.append(cobots[1].heartbeat())
        for key, value in CONFIGS.items():
            if abs(t - key) < 0.5 / RATE_HZ:
                config = value
        if k % round(RATE_HZ) == 0:
            frames += [cb.heartbeat() for cb in cobots]
        if k % 3 == 0:  # housekeeping at ~8 Hz
            frames += [f for cb in cobots for f in cb.housekeeping(t)]
        if config >= 0 and k % round(RATE_HZ / 2) == 0:
            rolled = max(0.0, t - 23.0) * 0.8 if t < 30.0 else 5.6
            frames.append(
                comp.shapeshifter_configuration_encode(
                    round(t * 1e6), config, 1, 2, 1, 3, 0, rolled, (1, 2), (0, 0), 4.0
                ).pack(comp)
            )
            frames.append(comp.heartbeat_encode(d.MAV_TYPE_ONBOARD_CONTROLLER, 8, 0, 0, 4).pack(comp))
        frames += [f for cb in cobots for f in cb.state(t)]
        for frame in frames:
            msg = parser.decode(bytearray(frame))
            recorder.handle(msg, t)
        for key, phase in PHASES.items():
            if abs(t - key) < 0.5 / RATE_HZ:
                recorder.log_phase(phase, "phase", t)
        for key, (level, text) in EVENTS.items():
            if abs(t - key) < 0.5 / RATE_HZ:
                recorder.log_events([Event(t, t, 1, Kind.ALARM, level, text)])
        recorder.tick(t)
    marks = [label for _p, label, _c in recorder.marks]
    events = recorder.events_logged
    recorder.close()
    return MissionRecording(path, events, marks)
