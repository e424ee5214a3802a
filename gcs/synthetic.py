"""MAVLink traffic shaped like a PX4-like Cobot's, for the benchmark and the tests' UDP peers.

The frames are real (encoded by the generated dialect, MAVLink 2, sequence numbers per sender);
only the motion is prescribed: the Cobot flies a horizontal circle of ``radius_m`` at ``alt_m``
with a steady yaw, rotors near hover. One ``state(t)`` is the four messages a state update
carries (ATTITUDE_QUATERNION: pose and rates; LOCAL_POSITION_NED; ACTUATOR_OUTPUT_STATUS: rotor
speeds; SHAPESHIFTER_ENERGY_STATUS: power), ``housekeeping(t)`` the slower ones.
"""

from __future__ import annotations

import math
import socket
import time
from typing import Any

from gcs.fleet.tracks import GeoOrigin
from mavlink_dialect import px4_modes
from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import new_codec

# titan.toml's world origin (the tests pass the loaded config's origin where it matters).
TITAN_ORIGIN = GeoOrigin(-14.5, -40.0, 0.0, 2574730.0)

STATE_MESSAGES = 4


class SyntheticCobot:
    def __init__(
        self,
        sysid: int,
        *,
        radius_m: float = 5.0,
        alt_m: float = 3.0,
        period_s: float = 20.0,
        hover_rad_s: float = 700.0,
        power_W: float = 60.0,
        origin: GeoOrigin = TITAN_ORIGIN,
    ) -> None:
        self.origin = origin
        self.sysid = sysid
        self.codec: Any = new_codec(sysid, 1)
        self.radius_m = radius_m
        self.alt_m = alt_m
        self.omega_rad_s = 2.0 * math.pi / period_s
        self.hover_rad_s = hover_rad_s
        self.power_W = power_W
        self.armed = True
        self.custom_mode = px4_modes.custom_mode(px4_modes.MAIN_OFFBOARD)

    def position(self, t_s: float) -> tuple[float, float, float]:
        a = self.omega_rad_s * t_s
        return (
            self.radius_m * math.cos(a),
            self.radius_m * math.sin(a) + 10.0 * (self.sysid - 1),
            -self.alt_m,
        )

    def state(self, t_s: float) -> list[bytes]:
        c = self.codec
        ms = round(t_s * 1000)
        a = self.omega_rad_s * t_s
        yaw = a + math.pi / 2
        q = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        x, y, z = self.position(t_s)
        v = self.radius_m * self.omega_rad_s
        n = self.hover_rad_s * (1.0 + 0.02 * math.sin(5.0 * t_s))
        speeds = [n, n * 0.99, n * 1.01, n] + [0.0] * 28
        energy_hJ = self.power_W * t_s / 100.0
        return [
            c.attitude_quaternion_encode(ms, *q, 0.01, -0.02, self.omega_rad_s, [0.0, 0.0, 0.0, 0.0]).pack(c),
            c.local_position_ned_encode(ms, x, y, z, -v * math.sin(a), v * math.cos(a), 0.0).pack(c),
            c.actuator_output_status_encode(round(t_s * 1e6), 4, speeds).pack(c),
            c.shapeshifter_energy_status_encode(
                round(t_s * 1e6), self.power_W, energy_hJ, 871.2 - energy_hJ, 2.0e4, 5.0e3
            ).pack(c),
        ]

    def heartbeat(self) -> bytes:
        c = self.codec
        base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (
            mavlink.MAV_MODE_FLAG_SAFETY_ARMED if self.armed else 0
        )
        return bytes(
            c.heartbeat_encode(
                mavlink.MAV_TYPE_QUADROTOR,
                mavlink.MAV_AUTOPILOT_PX4,
                base,
                self.custom_mode,
                mavlink.MAV_STATE_ACTIVE,
            ).pack(c)
        )

    def housekeeping(self, t_s: float) -> list[bytes]:
        """SYS_STATUS, BATTERY_STATUS, EXTENDED_SYS_STATE, GLOBAL_POSITION_INT, DOCK_STATUS."""
        c = self.codec
        ms = round(t_s * 1000)
        used_hJ = self.power_W * t_s / 100.0
        pct = max(0, int(100 - used_hJ / 8.712))
        n, e, d = self.position(t_s)
        o = self.origin
        lat = round((o.lat_deg + math.degrees(n / o.body_radius_m)) * 1e7)
        lon = round(
            (o.lon_deg + math.degrees(e / (o.body_radius_m * math.cos(math.radians(o.lat_deg))))) * 1e7
        )
        alt_mm = round((o.alt_m - d) * 1000)
        return [
            c.sys_status_encode(0, 0, 0, 100, 11600, 540, pct, 0, 0, 0, 0, 0, 0).pack(c),
            c.battery_status_encode(0, 0, 0, 2500, [3870] * 3 + [65535] * 7, 540, -1, int(used_hJ), pct).pack(
                c
            ),
            c.extended_sys_state_encode(0, mavlink.MAV_LANDED_STATE_IN_AIR).pack(c),
            c.global_position_int_encode(ms, lat, lon, alt_mm, round(self.alt_m * 1000), 0, 0, 0, 65535).pack(
                c
            ),
            c.shapeshifter_dock_status_encode(round(t_s * 1e6), [0, 0], [0, 0], [0.0, 0.0], 0, 0, 0).pack(c),
        ]


class TrafficSource:
    """Sends two (or more) synthetic Cobots' traffic over a real UDP socket to ``port``.

    ``run(ticks)`` sends ``ticks`` state updates per Cobot at ``rate_hz`` of vehicle time (paced
    in wall time when ``pace``), a heartbeat every second and housekeeping at 10 Hz; it returns
    how many datagrams of each kind went out, for the tests to compare with what was recorded.
    """

    def __init__(
        self,
        port: int,
        sysids: tuple[int, ...] = (1, 2),
        rate_hz: float = 250.0,
        host: str = "127.0.0.1",
        t0_s: float = 10.0,
    ) -> None:
        self.addr = (host, port)
        self.cobots = [SyntheticCobot(s) for s in sysids]
        self.rate_hz = rate_hz
        self.t0_s = t0_s
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 1 << 22)
        self.sent: dict[str, int] = {"state": 0, "heartbeat": 0, "housekeeping": 0, "other": 0}
        self.tick = 0

    def send_raw(self, data: bytes) -> None:
        self.sock.sendto(data, self.addr)
        self.sent["other"] += 1

    def run(self, ticks: int, pace: bool = True) -> None:
        per_s = round(self.rate_hz)
        start = time.monotonic()
        for _ in range(ticks):
            k = self.tick
            t = self.t0_s + k / self.rate_hz
            for cb in self.cobots:
                if k % per_s == 0:
                    self.sock.sendto(cb.heartbeat(), self.addr)
                    self.sent["heartbeat"] += 1
                if k % max(1, per_s // 10) == 0:
                    for f in cb.housekeeping(t):
                        self.sock.sendto(f, self.addr)
                        self.sent["housekeeping"] += 1
                for f in cb.state(t):
                    self.sock.sendto(f, self.addr)
                    self.sent["state"] += 1
            self.tick += 1
            if pace:
                ahead = start + self.tick / self.rate_hz - time.monotonic()
                if ahead > 0:
                    time.sleep(ahead)

    @property
    def t_vehicle_s(self) -> float:
        """Vehicle time of the last state sent."""
        return self.t0_s + (self.tick - 1) / self.rate_hz

    def close(self) -> None:
        self.sock.close()
