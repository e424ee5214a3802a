"""Two scripted Cobots and a GCS on real UDP sockets around an in-process companion (vehicle time).

Each :class:`ScriptedCobot` speaks MAVLink as a PX4 Cobot does, at the message level: HIGHRES_IMU
every 20 ms step (the companion's clock: ``VehicleClock``), telemetry at 10 Hz (HEARTBEAT,
SYS_STATUS, EXTENDED_SYS_STATE, LOCAL_POSITION_NED, GLOBAL_POSITION_INT, ATTITUDE,
SHAPESHIFTER_DOCK_STATUS), COMMAND_ACKs for arm, DO_SET_MODE, SHAPESHIFTER_PEM and
SHAPESHIFTER_DOCK_PREPARE, and an offboard position target flown at a bounded speed. Docking
latches when the top is within 3 cm over the base's face with both PEMs engaged and the base in
dock pose; the interface opens when both PEMs are released and the top's rotors are driven.

Faults are injected per Cobot: ``answers[command]`` = a MAV_RESULT to answer instead of ACCEPTED,
``"ignore"`` (no ack) or ``"in_progress"`` (IN_PROGRESS, forever), or a function of the
COMMAND_LONG that returns one of those; flags for what an accepted
command then does not do (``stuck_dock_pose``, ``stuck_mode``, ``stuck_pems``, ``stuck_armed``),
``no_latch``, ``no_lift``, ``no_climb``, ``speed_m_s`` 0 (it cannot move), ``bias_ne_m`` (it
settles that far off its offboard target, as in a steady wind), messages it does not
send (``mute``), and a pair rate it reports while docked (``gyro_y_rad_s``: rolled by hand, or
wedged when the motors cannot turn it). The GCS side keeps what an operator receives: STATUSTEXT
(chunks joined), COMMAND_ACK and SHAPESHIFTER_CONFIGURATION. Nothing of the companion's inside is
read: only what crosses the sockets.
"""

from __future__ import annotations

import math
import socket
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from companion.airframe.loader import load_airframe
from companion.bridge.framing import FrameSplitter
from companion.bridge.links import UdpLink, open_link
from companion.mainloop import Companion, VehicleClock
from companion.pair.state import PairConfig
from companion.settings import CompanionSettings
from mavlink_dialect import loader, px4_modes
from mavlink_dialect.generated import shapeshifter as d

CFG = load_airframe("titan")
COMPANION = 191
STEP_US = 20_000  # 50 Hz: within the companion's 0.05 s IMU timeout
LAT0_DEG, LON0_DEG = 10.0, -160.0
R_BODY_M = CFG.world.body_radius_m
FACE_M = 0.1  # the docked top's CoM above the base's (scripted, not the SITL's geometry)
MODE_OFFBOARD = px4_modes.custom_mode(px4_modes.MAIN_OFFBOARD)
MODE_LOITER = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER)


class Endpoint:
    """A UDP socket that speaks MAVLink as one system."""

    def __init__(self, sysid: int, compid: int, dest: tuple[str, int] | None) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
        self.sock.setblocking(False)
        self.mav = loader.new_codec(sysid, compid)
        self.dec = loader.new_codec(0, 0)
        self.split = FrameSplitter()
        self.dest = dest
        self.cut = False  # a cut link: nothing sent, nothing received

    @property
    def port(self) -> int:
        return int(self.sock.getsockname()[1])

    def send(self, name: str, *args: Any) -> None:
        assert self.dest is not None
        msg = getattr(self.mav, f"{name}_encode")(*args)
        if not self.cut:
            self.sock.sendto(bytes(msg.pack(self.mav)), self.dest)

    def receive(self) -> list[Any]:
        got = []
        while True:
            try:
                data, addr = self.sock.recvfrom(65535)
            except BlockingIOError:
                return got
            if self.dest is None:
                self.dest = addr
            if not self.cut:
                got += [self.dec.decode(bytearray(f.raw)) for f in self.split.split(data)]

    def close(self) -> None:
        self.sock.close()


@dataclass
class ScriptedCobot:
    sysid: int
    ep: Endpoint
    armed: bool = True
    in_air: bool = False
    mode: int = MODE_LOITER
    pos_ned_m: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # shared world NED
    yaw_rad: float = 0.0
    battery_pct: int = 80
    dock_pose: bool = False
    docked: bool = False
    pems: bool = False  # engaged (unpowered: holding)
    target_ned_m: tuple[float, float, float] | None = None
    speed_m_s: float = 1.0
    gyro_y_rad_s: float = 0.0
    answers: dict[int, Any] = field(default_factory=dict)
    stuck_dock_pose: bool = False
    stuck_mode: bool = False
    stuck_pems: bool = False
    stuck_armed: bool = False
    no_latch: bool = False
    no_lift: bool = False
    no_climb: bool = False
    bias_ne_m: tuple[float, float] = (0.0, 0.0)  # where it settles off its target (a steady wind)
    on_face: bool = False  # the top rests on the base's face (contact), latched or not
    mute: set[str] = field(default_factory=set)
    in_progress: dict[int, Any] = field(default_factory=dict)  # commands answered IN_PROGRESS
    received: list[Any] = field(default_factory=list)

    def on_command(self, m: Any) -> None:
        how = self.answers.get(m.command, d.MAV_RESULT_ACCEPTED)
        if callable(how):
            how = how(m)
        if how == "ignore":
            return
        if how == "in_progress":  # as PX4 for a long command: IN_PROGRESS again and again
            self.in_progress[m.command] = m
        result = d.MAV_RESULT_IN_PROGRESS if how == "in_progress" else int(how)
        if result == d.MAV_RESULT_ACCEPTED:
            self._apply(m)
        self.ep.send("command_ack", m.command, result, 0, 0, m.get_srcSystem(), m.get_srcComponent())

    def _apply(self, m: Any) -> None:
        c = m.command
        if c == loader.CMD_DOCK_PREPARE and not self.stuck_dock_pose:
            self.dock_pose = m.param1 > 0.5
        elif c == d.MAV_CMD_DO_SET_MODE and not self.stuck_mode:
            self.mode = px4_modes.custom_mode(int(m.param2), int(m.param3))
        elif c == loader.CMD_PEM and not self.stuck_pems:
            self.pems = m.param1 > 0.5
        elif c == d.MAV_CMD_COMPONENT_ARM_DISARM and not self.stuck_armed:
            self.armed = m.param1 > 0.5

    def imu(self, t_us: int) -> None:
        if "HIGHRES_IMU" not in self.mute:
            gy = self.gyro_y_rad_s if self.docked else 0.0
            self.ep.send("highres_imu", t_us, 0.0, 0.0, -1.35, 0.0, gy, 0.0, 0, 0, 0, 0, 0, 0, 0, 0)

    def telemetry(self, t_us: int, partner: int) -> None:
        send, mute = self.ep.send, self.mute
        armed = d.MAV_MODE_FLAG_SAFETY_ARMED if self.armed else 0
        if "HEARTBEAT" not in mute:
            send("heartbeat", d.MAV_TYPE_QUADROTOR, d.MAV_AUTOPILOT_PX4,
                 d.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | armed, self.mode, d.MAV_STATE_ACTIVE)  # fmt: skip
        for cmd, m in self.in_progress.items():
            send("command_ack", cmd, d.MAV_RESULT_IN_PROGRESS, 0, 0, m.get_srcSystem(), m.get_srcComponent())
        send("sys_status", 0, 0, 0, 0, 11000, 0, self.battery_pct, 0, 0, 0, 0, 0, 0)
        landed = d.MAV_LANDED_STATE_IN_AIR if self.in_air else d.MAV_LANDED_STATE_ON_GROUND
        send("extended_sys_state", 0, landed)
        n, e, dn = self.pos_ned_m
        ms = t_us // 1000
        if "LOCAL_POSITION_NED" not in mute:
            send("local_position_ned", ms, n, e, dn, 0.0, 0.0, 0.0)
        if "GLOBAL_POSITION_INT" not in mute:
            lat = LAT0_DEG + math.degrees(n / R_BODY_M)
            lon = LON0_DEG + math.degrees(e / (R_BODY_M * math.cos(math.radians(LAT0_DEG))))
            send("global_position_int", ms, round(lat * 1e7), round(lon * 1e7), round(-dn * 1000),
                 round(-dn * 1000), 0, 0, 0, 0)  # fmt: skip
        if "ATTITUDE" not in mute:
            send("attitude", ms, 0.0, 0.0, self.yaw_rad, 0.0, 0.0, 0.0)
        pem = d.SHAPESHIFTER_PEM_ENGAGED if self.pems else d.SHAPESHIFTER_PEM_RELEASED
        touch = int(self.docked or self.on_face)
        send("shapeshifter_dock_status", t_us, [pem, pem], [touch] * 2, [90.0, 90.0],
             partner if self.docked else 0, int(self.docked), int(self.dock_pose))  # fmt: skip


class ScriptedPair:
    """Cobot 0 (sysid 1, the top) flying 2 m north of and 2 m above Cobot 1 (sysid 2, the base),
    which is landed and disarmed; the companion (default settings) between them and the GCS."""

    def __init__(self, settings: CompanionSettings | None = None) -> None:
        self.gcs = Endpoint(255, 190, None)
        links = [open_link("udpin:127.0.0.1:0", f"cobot{i}") for i in range(2)]
        gcs_link = open_link(f"udpout:127.0.0.1:{self.gcs.port}", "gcs")
        assert isinstance(gcs_link, UdpLink)
        assert all(isinstance(lk, UdpLink) for lk in links)
        self.companion = Companion(links, gcs_link, CFG, settings or CompanionSettings(), VehicleClock())
        self.gcs.dest = gcs_link.local_address
        eps = [Endpoint(i + 1, 1, lk.local_address) for i, lk in enumerate(links)]  # type: ignore[union-attr]
        self.top = ScriptedCobot(1, eps[0], armed=True, in_air=True, pos_ned_m=[2.0, 0.0, -2.0])
        self.base = ScriptedCobot(2, eps[1], armed=False, in_air=False)
        self.cobots = (self.top, self.base)
        self.t_us = 1_000_000
        self.k = 0
        self.texts: list[tuple[int, str]] = []  # (severity, text) from the companion
        self.acks: list[tuple[int, int]] = []  # (command, result) to the GCS
        self.configs: list[int] = []  # SHAPESHIFTER_CONFIGURATION.configuration, in order
        self.safety_stop = False
        self._chunks: dict[int, list[bytes]] = {}
        self.on_step: list[Callable[[ScriptedPair], None]] = []

    # -- time -----------------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        dt = STEP_US * 1e-6
        for _ in range(n):
            self.t_us += STEP_US
            for c in self.cobots:
                self._move(c, dt)
                c.imu(self.t_us)
            if self.k % 5 == 0:
                for c in self.cobots:
                    c.telemetry(self.t_us, 3 - c.sysid)
            self.k += 1
            for _ in range(3):
                self.companion.poll(0.0)
            for c in self.cobots:
                for m in c.ep.receive():
                    self._cobot_rx(c, m)
            for m in self.gcs.receive():
                self._gcs_rx(m)
            for hook in self.on_step:
                hook(self)

    def run_until(self, cond: Callable[[], bool], vehicle_s: float, what: str) -> None:
        for _ in range(round(vehicle_s / (STEP_US * 1e-6))):
            if cond():
                return
            self.step()
        if not cond():
            raise AssertionError(f"not {what} within {vehicle_s} s (vehicle time); said: {self.texts[-8:]}")

    # -- the vehicles' side ---------------------------------------------------------------
    def _cobot_rx(self, c: ScriptedCobot, m: Any) -> None:
        c.received.append(m)
        del c.received[:-3000]
        t = m.get_type()
        if t == "COMMAND_LONG" and m.target_system in (0, c.sysid):
            c.on_command(m)
        elif t == "SET_POSITION_TARGET_LOCAL_NED" and m.target_system == c.sysid:
            c.target_ned_m = (m.x, m.y, m.z)
        elif t == "SHAPESHIFTER_MOTOR_COMMAND" and m.target_system == c.sysid and c is self.top:
            top, base = self.top, self.base
            free = top.docked and not top.pems and not base.pems and not top.no_lift
            if free and min(m.rotor_speed) > 100.0:  # driven to lift: the interface opens
                top.docked = base.docked = False
                top.in_air = True
                top.pos_ned_m[2] -= 0.05

    def _move(self, c: ScriptedCobot, dt: float) -> None:
        if c.docked or c.target_ned_m is None or c.mode != MODE_OFFBOARD or not c.armed or not c.in_air:
            return
        face = self.base.pos_ned_m[2] - FACE_M
        goal = list(c.target_ned_m)
        goal[0] += c.bias_ne_m[0]
        goal[1] += c.bias_ne_m[1]
        if c is self.top:
            goal[2] = min(goal[2], face)  # the base is in the way
            if c.no_climb:
                goal[2] = max(goal[2], c.pos_ned_m[2])
        err = [g - p for g, p in zip(goal, c.pos_ned_m, strict=True)]
        dist = math.sqrt(sum(x * x for x in err))
        if dist > 1e-9:
            step = min(dist, c.speed_m_s * dt)
            c.pos_ned_m = [p + x / dist * step for p, x in zip(c.pos_ned_m, err, strict=True)]
        base = self.base
        over = math.hypot(c.pos_ned_m[0] - base.pos_ned_m[0], c.pos_ned_m[1] - base.pos_ned_m[1]) < 0.03
        on_face = c.pos_ned_m[2] >= face - 1e-6
        if c is self.top:
            c.on_face = over and on_face
        if c is self.top and over and on_face and base.dock_pose and c.pems and base.pems and not c.no_latch:
            c.docked = base.docked = True

    # -- the operator's side --------------------------------------------------------------
    def _gcs_rx(self, m: Any) -> None:
        if m.get_srcSystem() != COMPANION:
            return
        t = m.get_type()
        if t == "STATUSTEXT":
            raw = m.text.encode() if isinstance(m.text, str) else bytes(m.text)
            if m.id == 0:
                self.texts.append((m.severity, raw.decode(errors="replace")))
                return
            self._chunks.setdefault(m.id, []).append(raw)
            if len(raw) < 50:
                self.texts.append((m.severity, b"".join(self._chunks.pop(m.id)).decode(errors="replace")))
        elif t == "COMMAND_ACK":
            self.acks.append((m.command, m.result))
        elif t == "SHAPESHIFTER_CONFIGURATION":
            self.configs.append(int(m.configuration))
            self.safety_stop = bool(m.safety_stop)

    def command(self, cmd: int, *params: float) -> None:
        p = [*params, 0, 0, 0, 0, 0, 0, 0][:7]
        self.gcs.send("command_long", COMPANION, COMPANION, cmd, 0, *p)

    def configuration(self) -> PairConfig | None:
        return PairConfig(self.configs[-1]) if self.configs else None

    def said(self, part: str) -> list[tuple[int, str]]:
        """The companion's STATUSTEXTs that contain ``part`` (severity, text)."""
        return [(s, t) for s, t in self.texts if part in t]

    def commands_to(self, c: ScriptedCobot, command: int) -> list[Any]:
        return [m for m in c.received if m.get_type() == "COMMAND_LONG" and m.command == command]

    # -- procedures -----------------------------------------------------------------------
    def start(self) -> None:
        """Both Cobots heard; the companion says SINGLE_FLIGHT."""
        self.run_until(lambda: self.configuration() == PairConfig.SINGLE_FLIGHT, 2.0, "SINGLE_FLIGHT")
        self.step(10)

    def request(self, config: PairConfig) -> int:
        """SET_CONFIGURATION (base 2, top 1, IMU 1); returns the COMMAND_ACK result."""
        n = len(self.acks)
        self.command(loader.CMD_SET_CONFIGURATION, config, 2, 1, 1)
        self.run_until(lambda: len(self.acks) > n, 1.0, "the ack")
        return self.acks[n][1]

    def dock(self) -> None:
        assert self.request(PairConfig.DOCKED) == d.MAV_RESULT_ACCEPTED, self.texts[-3:]
        self.run_until(lambda: self.configuration() == PairConfig.DOCKED, 60.0, "DOCKED")
        self.step(25)

    def close(self) -> None:
        self.companion.close()
        for e in (self.gcs, self.top.ep, self.base.ep):
            e.close()
