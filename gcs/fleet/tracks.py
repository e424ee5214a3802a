"""What the GCS knows of each system, as plain mutable records updated by ``Fleet``.

Frames and units are in the names: ``p_world_ned_m`` is NED about the world origin (the Home-base,
``world.origin_*`` in the config), ``p_local_ned_m`` the vehicle's own LOCAL_POSITION_NED frame,
``omega_B_rad_s`` the body rate in the Cobot's FRD frame. Quaternions are (w, x, y, z) rotating FRD
vectors into NED, as MAVLink's ATTITUDE_QUATERNION.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from mavlink_dialect.generated import shapeshifter as mavlink

_ON_GROUND: int = mavlink.MAV_LANDED_STATE_ON_GROUND
_IN_AIR: tuple[int, ...] = (
    mavlink.MAV_LANDED_STATE_IN_AIR,
    mavlink.MAV_LANDED_STATE_TAKEOFF,
    mavlink.MAV_LANDED_STATE_LANDING,
)

Vec3 = tuple[float, float, float]
Vec4 = tuple[float, float, float, float]

_NAN3: Vec3 = (math.nan, math.nan, math.nan)
_NAN4: Vec4 = (math.nan, math.nan, math.nan, math.nan)


@dataclass(frozen=True, slots=True)
class GeoOrigin:
    """The world origin for GLOBAL_POSITION_INT -> world NED (equirectangular about the origin)."""

    lat_deg: float
    lon_deg: float
    alt_m: float
    body_radius_m: float

    def to_ned(self, lat_deg: float, lon_deg: float, alt_m: float) -> Vec3:
        r = self.body_radius_m
        north = math.radians(lat_deg - self.lat_deg) * r
        dlon = (lon_deg - self.lon_deg + 180.0) % 360.0 - 180.0
        east = math.radians(dlon) * r * math.cos(math.radians(self.lat_deg))
        return (north, east, -(alt_m - self.alt_m))

    def to_geo(self, north_m: float, east_m: float, down_m: float) -> Vec3:
        """(lat_deg, lon_deg, alt_m AMSL) of a world NED point: the inverse of ``to_ned``, the
        SITL's projection (``sitl_models/vehicle/geodesy.py: ned_to_geo``)."""
        r = self.body_radius_m
        lat = self.lat_deg + math.degrees(north_m / r)
        lon = self.lon_deg + math.degrees(east_m / (r * math.cos(math.radians(self.lat_deg))))
        lon = (lon + 180.0) % 360.0 - 180.0
        return (lat, lon, self.alt_m - down_m)


class LinkStats:
    """Per (sysid, compid): packets, packets lost (sequence gaps), arrival times for the rate.

    A gap in a source's sequence is a lost packet only if nothing withheld it on purpose: the
    companion, as a router, answers the Cobots' TIMESYNC itself (250 a second each in lockstep)
    and keeps the frames addressed to it, and reports how many per source in
    SHAPESHIFTER_CONFIGURATION (``withheld_report``). Once a report came, ``lost`` is the gaps
    less the frames withheld since the first report, updated on each report (2 Hz); without a
    router (a direct link) every gap counts. Gaps before the first report are not counted lost.
    """

    __slots__ = (
        "_base", "_lost_reported", "arrivals", "first_wall_s", "gaps", "last_seq", "last_wall_s", "received"
    )  # fmt: skip

    def __init__(self) -> None:
        self.received = 0
        self.gaps = 0  # every missing sequence number, withheld or lost
        self.last_seq = -1
        self.last_wall_s = math.nan
        self.first_wall_s = math.nan
        self.arrivals: deque[float] = deque(maxlen=4096)
        self._base: tuple[int, int] | None = None  # (gaps, withheld) at the first report
        self._lost_reported = 0

    @property
    def lost(self) -> int:
        return self.gaps if self._base is None else self._lost_reported

    @property
    def reported(self) -> bool:
        """A router has reported what it withheld of this source (``lost`` discounts it)."""
        return self._base is not None

    def withheld_report(self, withheld: int) -> None:
        """A router says it withheld ``withheld`` frames of this source so far (cumulative)."""
        if self._base is None:
            self._base = (self.gaps, withheld)
        gaps0, withheld0 = self._base
        self._lost_reported = max(0, (self.gaps - gaps0) - (withheld - withheld0))

    def packet(self, seq: int, t_wall_s: float) -> None:
        if self.last_seq >= 0:
            gap = (seq - self.last_seq - 1) & 0xFF
            if gap < 128:  # larger gaps are duplicates or reordering, not loss
                self.gaps += gap
        self.last_seq = seq
        if self.received == 0:
            self.first_wall_s = t_wall_s
        self.received += 1
        self.last_wall_s = t_wall_s
        self.arrivals.append(t_wall_s)

    def rate_hz(self, t_wall_s: float, window_s: float = 1.0) -> float:
        arr = self.arrivals
        while arr and arr[0] < t_wall_s - window_s:
            arr.popleft()
        return len(arr) / window_s


class CobotTrack:
    """One Cobot (an autopilot, compid 1) as its telemetry describes it."""

    __slots__ = (
        "armed",
        "autopilot",
        "battery_current_A",
        "battery_energy_J",
        "battery_remaining_pct",
        "battery_voltage_V",
        "custom_mode",
        "dock",
        "energy_remaining_J",
        "energy_used_J",
        "global_alt_m",
        "global_lat_deg",
        "global_lon_deg",
        "heartbeats",
        "landed_state",
        "last_heartbeat_wall_s",
        "mav_type",
        "mode",
        "offset_ned_m",
        "omega_B_rad_s",
        "p_local_ned_m",
        "p_world_ned_m",
        "power_W",
        "q_ned_frd",
        "range_fly_m",
        "range_roll_m",
        "relative_alt_m",
        "rotor_cmd_rad_s",
        "rotor_speed_rad_s",
        "sysid",
        "system_status",
        "t_local_ms",
        "t_vehicle_s",
        "texts",
        "v_local_ned_m_s",
    )

    def __init__(self, sysid: int) -> None:
        self.sysid = sysid
        self.t_vehicle_s = 0.0
        self.heartbeats = 0
        self.last_heartbeat_wall_s = math.nan
        self.mav_type = -1
        self.autopilot = -1
        self.armed = False
        self.custom_mode = 0
        self.mode = "UNKNOWN"
        self.system_status = 0
        self.landed_state: int = mavlink.MAV_LANDED_STATE_UNDEFINED
        self.q_ned_frd: Vec4 = (1.0, 0.0, 0.0, 0.0)
        self.omega_B_rad_s: Vec3 = _NAN3
        self.p_local_ned_m: Vec3 = _NAN3
        self.v_local_ned_m_s: Vec3 = _NAN3
        self.t_local_ms = -1
        self.offset_ned_m: Vec3 = (0.0, 0.0, 0.0)
        self.p_world_ned_m: Vec3 = _NAN3
        self.global_lat_deg = math.nan
        self.global_lon_deg = math.nan
        self.global_alt_m = math.nan
        self.relative_alt_m = math.nan
        self.battery_voltage_V = math.nan
        self.battery_current_A = math.nan
        self.battery_remaining_pct = math.nan
        self.battery_energy_J = math.nan  # BATTERY_STATUS.energy_consumed, J
        self.power_W = math.nan  # SHAPESHIFTER_ENERGY_STATUS: the power model
        self.energy_used_J = math.nan
        self.energy_remaining_J = math.nan
        self.range_roll_m = math.nan
        self.range_fly_m = math.nan
        self.rotor_speed_rad_s: Vec4 = _NAN4  # measured (actuator outputs)
        self.rotor_cmd_rad_s: Vec4 = _NAN4  # commanded (SHAPESHIFTER_MOTOR_COMMAND)
        self.dock = DockTrack()
        self.texts: deque[tuple[float, int, str]] = deque(maxlen=32)  # (t_wall_s, severity, text)

    @property
    def altitude_m(self) -> float:
        """Height above the world origin's datum (up positive)."""
        return -self.p_world_ned_m[2]

    @property
    def speed_m_s(self) -> float:
        v = self.v_local_ned_m_s
        return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])

    @property
    def in_air(self) -> bool:
        return self.landed_state in _IN_AIR

    @property
    def on_ground(self) -> bool:
        return self.landed_state == _ON_GROUND


class DockTrack:
    """The Cobot's SHAPESHIFTER_DOCK_STATUS."""

    __slots__ = ("contact", "dock_pose", "docked", "holding_force_N", "partner_sysid", "pem_engaged", "seen")

    def __init__(self) -> None:
        self.seen = False
        self.pem_engaged = (False, False)
        self.contact = (False, False)
        self.holding_force_N = (0.0, 0.0)
        self.partner_sysid = 0
        self.docked = False
        self.dock_pose = False


class CompanionTrack:
    """The companion (HEARTBEAT MAV_TYPE_ONBOARD_CONTROLLER) and its SHAPESHIFTER_CONFIGURATION."""

    __slots__ = (
        "base_sysid",
        "cobot_sysid",
        "compid",
        "configuration",
        "frames_withheld",
        "imu_sysid",
        "last_heartbeat_wall_s",
        "link_ok",
        "max_roll_rate_rad_s",
        "rolled_distance_m",
        "safety_stop",
        "seen_configuration",
        "sysid",
        "t_vehicle_s",
        "top_sysid",
    )

    def __init__(self, sysid: int, compid: int) -> None:
        self.sysid = sysid
        self.compid = compid
        self.last_heartbeat_wall_s = math.nan
        self.seen_configuration = False
        self.configuration = 0
        self.imu_sysid = 0
        self.base_sysid = 0
        self.top_sysid = 0
        self.link_ok = 0
        self.safety_stop = False
        self.rolled_distance_m = 0.0
        self.t_vehicle_s = 0.0
        self.cobot_sysid: tuple[int, ...] = (0, 0)  # per link i, as the companion reports it
        self.frames_withheld: tuple[int, ...] = (0, 0)  # per link i: not forwarded to the GCS
        self.max_roll_rate_rad_s = math.nan  # the companion's roll rate limit (NaN: not reported)


@dataclass(frozen=True, slots=True)
class AckRecord:
    """One COMMAND_ACK as received (``index`` counts every ack since the session started)."""

    index: int
    t_wall_s: float
    sysid: int
    compid: int
    command: int
    result: int
    progress: int
    result_param2: int
    target_system: int
    target_component: int
