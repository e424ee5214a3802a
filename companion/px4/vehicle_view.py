"""What the companion knows about one Cobot, updated from the messages that Cobot sends.

Times (``*_s``) are on the companion's clock (vehicle time in lockstep, monotonic wall time
otherwise), set when the message was received. Positions are the vehicle's own local NED frame
(its EKF origin) and its global position; ``delta_ned_m`` relates two Cobots through the latter so
that the companion never assumes that both share one local origin (on hardware they do not).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import Any

from companion.pair.state import CobotFacts
from mavlink_dialect import px4_modes
from mavlink_dialect.generated import shapeshifter as d

Vec3 = tuple[float, float, float]

LANDED_ON_GROUND = d.MAV_LANDED_STATE_ON_GROUND
LANDED_IN_AIR = d.MAV_LANDED_STATE_IN_AIR

PX4_MAIN_AUTO = px4_modes.MAIN_AUTO
PX4_MAIN_OFFBOARD = px4_modes.MAIN_OFFBOARD
PX4_SUB_AUTO_LOITER = px4_modes.SUB_AUTO_LOITER
PX4_SUB_AUTO_LAND = px4_modes.SUB_AUTO_LAND
px4_custom_mode = px4_modes.custom_mode
OFFBOARD_CUSTOM_MODE = px4_custom_mode(PX4_MAIN_OFFBOARD)


@dataclass(slots=True)
class LinkHealth:
    """Loss from MAVLink sequence gaps, latency from TIMESYNC round trips (companion-initiated)."""

    received: int = 0
    lost: int = 0
    last_seq: dict[tuple[int, int], int] = field(default_factory=dict)
    rtt_s: float | None = None
    rtt_max_s: float = 0.0
    rtt_recent_s: deque[float] = field(default_factory=lambda: deque(maxlen=5))

    def on_rtt(self, rtt_s: float) -> None:
        self.rtt_s = rtt_s
        self.rtt_max_s = max(self.rtt_max_s, rtt_s)
        self.rtt_recent_s.append(rtt_s)

    @property
    def rtt_median_s(self) -> float | None:
        """The median of the last five round trips (one outlier, a stall, does not count)."""
        if not self.rtt_recent_s:
            return None
        return sorted(self.rtt_recent_s)[len(self.rtt_recent_s) // 2]

    def on_seq(self, sysid: int, compid: int, seq: int) -> None:
        key = (sysid, compid)
        last = self.last_seq.get(key)
        if last is not None:
            gap = (seq - last - 1) & 0xFF
            if gap < 128:  # a large backward step is a reboot or reordering, not 200 losses
                self.lost += gap
        self.last_seq[key] = seq
        self.received += 1

    @property
    def loss_fraction(self) -> float:
        total = self.received + self.lost
        return self.lost / total if total else 0.0


@dataclass(slots=True)
class CobotView:
    index: int
    sysid: int
    compid: int = 1
    last_rx_s: float | None = None
    last_heartbeat_s: float | None = None
    armed: bool = False
    custom_mode: int = 0
    system_status: int = 0
    landed_state: int = d.MAV_LANDED_STATE_UNDEFINED
    local_ned_m: Vec3 | None = None
    v_ned_m_s: Vec3 | None = None
    lat_deg: float | None = None
    lon_deg: float | None = None
    alt_m: float | None = None
    yaw_rad: float | None = None
    battery_pct: float | None = None
    docked: bool = False
    dock_pose: bool = False
    contact: tuple[bool, bool] = (False, False)
    pem_engaged: tuple[bool, bool] = (False, False)
    partner_sysid: int = 0
    gyro_B_rad_s: Vec3 | None = None
    imu_time_us: int | None = None
    last_imu_s: float | None = None
    statustexts: list[str] = field(default_factory=list)
    health: LinkHealth = field(default_factory=LinkHealth)

    @property
    def in_offboard(self) -> bool:
        return (self.custom_mode & 0x00FF0000) == OFFBOARD_CUSTOM_MODE

    @property
    def landed(self) -> bool | None:
        if self.landed_state == LANDED_ON_GROUND:
            return True
        if self.landed_state == d.MAV_LANDED_STATE_UNDEFINED:
            return None
        return False

    @property
    def speed_m_s(self) -> float | None:
        v = self.v_ned_m_s
        return None if v is None else math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])

    def link_ok(self, now_s: float, timeout_s: float) -> bool:
        return self.last_rx_s is not None and now_s - self.last_rx_s <= timeout_s

    def facts(self, now_s: float, link_timeout_s: float) -> CobotFacts:
        return CobotFacts(
            sysid=self.sysid,
            link_ok=self.link_ok(now_s, link_timeout_s),
            armed=self.armed,
            landed=self.landed,
            speed_m_s=self.speed_m_s,
            battery_pct=self.battery_pct,
            docked=self.docked,
            dock_pose=self.dock_pose,
        )

    def update(self, msg: Any, now_s: float) -> None:
        """Fold one decoded pymavlink message from this Cobot into the view."""
        t = msg.get_type()
        if t == "HIGHRES_IMU":
            self.gyro_B_rad_s = (msg.xgyro, msg.ygyro, msg.zgyro)
            self.imu_time_us = msg.time_usec
            self.last_imu_s = now_s
        elif t == "HEARTBEAT":
            if msg.type in (d.MAV_TYPE_GCS, d.MAV_TYPE_ONBOARD_CONTROLLER):
                return
            self.last_heartbeat_s = now_s
            self.armed = bool(msg.base_mode & d.MAV_MODE_FLAG_SAFETY_ARMED)
            self.custom_mode = msg.custom_mode
            self.system_status = msg.system_status
            self.compid = msg.get_srcComponent()
        elif t == "LOCAL_POSITION_NED":
            self.local_ned_m = (msg.x, msg.y, msg.z)
            self.v_ned_m_s = (msg.vx, msg.vy, msg.vz)
        elif t == "GLOBAL_POSITION_INT":
            self.lat_deg = msg.lat * 1e-7
            self.lon_deg = msg.lon * 1e-7
            self.alt_m = msg.alt * 1e-3
        elif t == "ATTITUDE":
            self.yaw_rad = msg.yaw
        elif t == "EXTENDED_SYS_STATE":
            self.landed_state = msg.landed_state
        elif t in {"SYS_STATUS", "BATTERY_STATUS"}:
            if msg.battery_remaining >= 0:
                self.battery_pct = float(msg.battery_remaining)
        elif t == "SHAPESHIFTER_DOCK_STATUS":
            self.docked = bool(msg.docked)
            self.dock_pose = bool(msg.dock_pose)
            self.contact = (bool(msg.contact[0]), bool(msg.contact[1]))
            self.pem_engaged = (
                msg.pem_state[0] == d.SHAPESHIFTER_PEM_ENGAGED,
                msg.pem_state[1] == d.SHAPESHIFTER_PEM_ENGAGED,
            )
            self.partner_sysid = msg.partner_sysid
        elif t == "STATUSTEXT":
            self.statustexts.append(str(msg.text))
            del self.statustexts[:-20]


def delta_ned_m(from_view: CobotView, to_view: CobotView, body_radius_m: float) -> Vec3 | None:
    """NED offset from one Cobot to another from their global positions (local tangent plane)."""
    if None in (
        from_view.lat_deg,
        from_view.lon_deg,
        from_view.alt_m,
        to_view.lat_deg,
        to_view.lon_deg,
        to_view.alt_m,
    ):
        return None
    assert from_view.lat_deg is not None
    assert to_view.lat_deg is not None
    assert from_view.lon_deg is not None
    assert to_view.lon_deg is not None
    assert from_view.alt_m is not None
    assert to_view.alt_m is not None
    lat0 = math.radians(from_view.lat_deg)
    dn = math.radians(to_view.lat_deg - from_view.lat_deg) * body_radius_m
    de = math.radians(to_view.lon_deg - from_view.lon_deg) * body_radius_m * math.cos(lat0)
    dd = -(to_view.alt_m - from_view.alt_m)
    return (dn, de, dd)
