"""A pair on free ports for end-to-end fault tests: the real SITL and companion as subprocesses
(started and stopped by a ``chain.Chain``), optional fault-injection proxies (``NetemProxy``, in
this process) on the Cobot links, and a pymavlink GCS in the test that talks to the companion.

Waits are on vehicle time (the newest time stamp any Cobot sent) or on conditions, each with a
wall cap that only bounds a hang. The companion can be SIGKILLed and started again on the same
ports without touching the SITL.
"""

from __future__ import annotations

import json
import math
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import mav_datagrams
from chain import ROOT, Chain, free_ports

from companion.pair.state import PairConfig
from gcs.fleet.statustext import TextJoiner
from mavlink_dialect import loader
from mavlink_dialect.command_retry import CommandRetry
from mavlink_dialect.generated import shapeshifter as d
from shapeshifter.children import Child
from sitl_models.netem import Direction, NetemProxy, NetemSettings

__all__ = ["COMPANION", "ROOT", "ZERO_TORQUE", "PairRig", "free_ports", "vehicle_time_s"]
COMPANION = 191
ZERO_TORQUE = d.SHAPESHIFTER_MOTOR_FLAG_ZERO_TORQUE


def vehicle_time_s(m: Any) -> float | None:
    """The vehicle time a message carries (s), if it carries one."""
    t = m.get_type()
    if t in ("HIGHRES_IMU", "SHAPESHIFTER_MOTOR_COMMAND", "ACTUATOR_OUTPUT_STATUS"):
        return float(m.time_usec) * 1e-6
    if t in ("ATTITUDE", "LOCAL_POSITION_NED", "ATTITUDE_QUATERNION", "GLOBAL_POSITION_INT"):
        return float(m.time_boot_ms) * 1e-3
    return None


class PairRig:
    """SITL (lockstep) + companion (lockstep), netem proxies on the Cobot links named in ``netem``
    (index -> settings) and, with ``gcs_netem``, on the companion's GCS link (up: companion -> GCS).
    ``realtime``: both without lockstep, the SITL at ``--speed 1`` and the companion on wall time.
    ``netem_processes`` (index -> ``shapeshifter netem`` options): a proxy of its own process on
    that Cobot link instead (no tap; its counters in ``netem_stopped`` after ``close``)."""

    def __init__(
        self,
        tmp: Path,
        *,
        netem: dict[int, NetemSettings] | None = None,
        gcs_netem: NetemSettings | None = None,
        trace_limit: int = 50_000,
        sitl_args: Sequence[str] = (),
        companion_args: Sequence[str] = (),
        watch_sitl_gcs: bool = False,
        realtime: bool = False,
        netem_processes: dict[int, Sequence[str]] | None = None,
    ) -> None:
        self.tmp = tmp
        self.realtime = realtime
        self.chain = Chain(tmp)
        self.cobot_ports = free_ports(2)
        (self.gcs_port,) = free_ports(1)
        self.companion_args = [*companion_args]
        self.companion: Child | None = None
        self.companion_runs = 0
        self.gcs = loader.mavlink_connection(
            f"udpin:127.0.0.1:{self.gcs_port}", source_system=255, source_component=190
        )
        self.gcs.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
        self.gcs_proxy: NetemProxy | None = None  # between the companion's GCS link and the test
        self.gcs_target_port = self.gcs_port
        if gcs_netem is not None:
            self.gcs_proxy = NetemProxy(("127.0.0.1", self.gcs_port), gcs_netem).start()
            self.gcs_target_port = self.gcs_proxy.address[1]
        try:  # what started is stopped if the rest does not start
            self.start_companion()
            self.proxies: dict[int, NetemProxy] = {}
            remote = list(self.cobot_ports)
            for i, settings in (netem or {}).items():
                p = NetemProxy(("127.0.0.1", self.cobot_ports[i]), settings, trace_limit=trace_limit)
                self.proxies[i] = p.start()
                remote[i] = p.address[1]
            self.netem_procs: dict[int, Child] = {}
            self.netem_stopped: dict[int, Any] = {}
            for i, options in (netem_processes or {}).items():
                child = self.chain.spawn(
                    [sys.executable, "-m", "shapeshifter.cli", "netem", "--listen", "127.0.0.1:0",
                     "--target", f"127.0.0.1:{self.cobot_ports[i]}", *options],
                    f"netem_{i}", stdout=subprocess.PIPE, text=True,
                )  # fmt: skip
                assert child.proc.stdout is not None
                line = child.proc.stdout.readline()  # "netem: listening on HOST:PORT -> HOST:PORT"
                assert line.startswith("netem: listening on "), line
                remote[i] = int(line.split()[3].rsplit(":", 1)[1])
                self.netem_procs[i] = child
            self.watch: socket.socket | None = None
            watch_port = None
            if watch_sitl_gcs:
                self.watch = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                self.watch.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
                self.watch.bind(("127.0.0.1", 0))
                self.watch.setblocking(False)
                watch_port = int(self.watch.getsockname()[1])
            self.watch_codec = loader.new_codec(0, 0)
            self.sitl = self.chain.sitl(
                lockstep=not realtime,
                speed=1.0 if realtime else 0.0,
                api_remote_ports=remote,
                gcs_remote_port=watch_port,
                args=["--seed", "3", *sitl_args],
            )
        except BaseException:
            self.chain.close()
            raise
        self.last: dict[tuple[int, str], Any] = {}
        self.texts: list[tuple[int, str, float]] = []  # (sysid, text, vehicle time when heard)
        self._joiner = TextJoiner()  # MAVLink 2 STATUSTEXT chunks joined
        self.t_vehicle_s = 0.0
        self.hooks: list[Callable[[Any], None]] = []
        self.watch_hooks: list[Callable[[Any], None]] = []
        # What each proxied vehicle sent (up), decoded from the proxy's trace once tapping starts:
        # (arrival on the proxy's clock, message).
        self.tapped: dict[int, list[tuple[float, Any]]] = {i: [] for i in self.proxies}
        # The motor commands each proxied vehicle was sent (down), likewise.
        self.commanded: dict[int, list[tuple[float, Any]]] = {i: [] for i in self.proxies}
        self._tap_seen: dict[int, int] | None = None  # deliveries of each proxy read so far
        self._tap_since_s = 0.0
        self._next_side_s = 0.0  # wall time of the next look at the tap and the watch socket
        self._tap_codec = {i: loader.new_codec(0, 0) for i in self.proxies}
        self._tap_down_codec = {i: loader.new_codec(0, 0) for i in self.proxies}

    # ---- processes -----------------------------------------------------------------------
    def start_companion(self) -> None:
        """A companion (again) on the same ports; returns once its links are open."""
        self.companion_runs += 1
        run = self.companion_runs
        self.companion = self.chain.companion(
            self.cobot_ports,
            self.gcs_target_port,
            lockstep=not self.realtime,
            args=["--stats", str(self.tmp / f"companion_stats_{run}.json"), *self.companion_args],
            name=f"companion_{run}",
        )

    def kill_companion(self) -> None:
        assert self.companion is not None
        self.companion.signal_group(signal.SIGKILL)
        assert self.companion.wait_exit(10) is not None

    def close(self) -> None:
        self.chain.close()  # the SITL, the netem processes, the companions: newest first
        for proxy in [*self.proxies.values(), *([self.gcs_proxy] if self.gcs_proxy else [])]:
            proxy.stop()
        for i, child in self.netem_procs.items():
            assert child.proc.stdout is not None
            lines = [x for x in child.proc.stdout.read().splitlines() if x.startswith("{")]
            self.netem_stopped[i] = json.loads(lines[-1]) if lines else None
        self.gcs.close()
        if self.watch is not None:
            self.watch.close()

    # ---- the GCS in the test -------------------------------------------------------------
    def pump(self, seconds: float = 0.05) -> None:
        end = time.monotonic() + seconds
        while True:
            if time.monotonic() >= self._next_side_s:
                self._next_side_s = time.monotonic() + 0.05
                self.pump_watch()
            got = mav_datagrams.messages(self.gcs, min(0.02, end - time.monotonic()))
            for m in got:
                self.on_message(m)
            if time.monotonic() >= end:
                return

    def on_message(self, m: Any) -> None:
        t, s = m.get_type(), m.get_srcSystem()
        if t == "BAD_DATA":
            return
        self.last[(s, t)] = m
        vt = vehicle_time_s(m)
        if vt is not None and s in (1, 2):
            self.t_vehicle_s = max(self.t_vehicle_s, vt)
        if t == "STATUSTEXT":
            text = self._joiner.add(s, m)
            if text is not None:
                self.texts.append((s, text, self.t_vehicle_s))
        for hook in self.hooks:
            hook(m)

    def start_tap(self, since_s: float) -> None:
        """Decode what the vehicles send through their proxies from ``since_s`` (proxy clock) on,
        and the motor commands they are sent."""
        self._tap_seen = dict.fromkeys(self.proxies, 0)
        self._tap_since_s = since_s
        self.tap()

    def tap(self) -> None:
        if self._tap_seen is None:
            return
        for i, proxy in self.proxies.items():
            self._tap_seen[i], new = proxy.deliveries_since(self._tap_seen[i])
            for dv in new:
                if dv.sent_s < self._tap_since_s:
                    continue
                if dv.direction is Direction.UP:
                    for m in self._tap_codec[i].parse_buffer(dv.release.data) or []:
                        self.tapped[i].append((dv.release.arrived_s, m))
                else:
                    for m in self._tap_down_codec[i].parse_buffer(dv.release.data) or []:
                        if m.get_type() == "SHAPESHIFTER_MOTOR_COMMAND":
                            self.commanded[i].append((dv.sent_s, m))

    def pump_watch(self) -> None:
        self.tap()
        if self.watch is None:
            return
        for _ in range(2000):
            try:
                data = self.watch.recv(65535)
            except BlockingIOError:
                return
            for m in self.watch_codec.parse_buffer(data) or []:
                vt = vehicle_time_s(m)
                if vt is not None:
                    self.t_vehicle_s = max(self.t_vehicle_s, vt)
                for hook in self.watch_hooks:
                    hook(m)

    def wait(self, cond: Callable[[], bool], sim_s: float, what: str, wall_s: float = 180.0) -> None:
        t0, w0 = self.t_vehicle_s, time.monotonic()
        while not cond():
            self.pump(0.02)
            if self.t_vehicle_s - t0 > sim_s or time.monotonic() - w0 > wall_s:
                said = "\n".join(f"{s} @{t:.2f}: {x}" for s, x, t in self.texts[-25:])
                raise AssertionError(f"timed out waiting for {what}; last STATUSTEXTs:\n{said}")

    def command(self, sysid: int, compid: int, cmd: int, *params: float, confirmation: int = 0) -> None:
        p = [*params, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0][:7]
        self.gcs.mav.command_long_send(sysid, compid, cmd, confirmation, *p)

    def ack(self, sysid: int, cmd: int) -> int | None:
        m = self.last.get((sysid, "COMMAND_ACK"))
        return int(m.result) if m is not None and m.command == cmd else None

    def command_acked(
        self, sysid: int, cmd: int, *params: float, sim_s: float = 5.0, resend_s: float = 1.0
    ) -> int:
        """Send a command and wait (vehicle time) for its final ack, sent again with the
        confirmation counted up every ``resend_s`` without one: MAVLink's command protocol as a
        GCS runs it (``mavlink_dialect.command_retry``, on the vehicle's clock; a dropped
        datagram costs a resend); the result."""
        self.last.pop((sysid, "COMMAND_ACK"), None)
        compid = sysid if sysid == COMPANION else 1
        retry = CommandRetry(timeout_s=resend_s, retries=255)
        seen: Any = None  # the ack folded in last (an IN_PROGRESS one stays in self.last)

        def acked_or_resent() -> bool:
            nonlocal seen
            m = self.last.get((sysid, "COMMAND_ACK"))
            if m is not None and m is not seen and m.command == cmd:
                seen = m
                if retry.on_ack(int(m.result), self.t_vehicle_s):
                    return True
            if retry.due(self.t_vehicle_s):
                self.command(sysid, compid, cmd, *params, confirmation=retry.confirmation)
            return False

        self.wait(acked_or_resent, sim_s, f"the ack of command {cmd}")
        assert retry.result is not None
        return retry.result

    def config(self) -> int | None:
        m = self.last.get((COMPANION, "SHAPESHIFTER_CONFIGURATION"))
        return None if m is None else int(m.configuration)

    def alt_m(self, sysid: int) -> float:
        m = self.last.get((sysid, "LOCAL_POSITION_NED"))
        return -m.z if m is not None else -math.inf

    def xy(self, sysid: int) -> tuple[float, float]:
        m = self.last[(sysid, "LOCAL_POSITION_NED")]
        return (m.x, m.y)

    def axis_xy(self) -> tuple[float, float]:
        (x1, y1), (x2, y2) = self.xy(1), self.xy(2)
        return (0.5 * (x1 + x2), 0.5 * (y1 + y2))

    def armed(self, sysid: int) -> bool:
        m = self.last.get((sysid, "HEARTBEAT"))
        return bool(m is not None and m.base_mode & d.MAV_MODE_FLAG_SAFETY_ARMED)

    def said(self, sysid: int, fragment: str, since: int = 0) -> bool:
        return any(s == sysid and fragment in t for s, t, _ in self.texts[since:])

    # ---- a docked pair -------------------------------------------------------------------
    def wait_ready(self) -> None:
        self.wait(lambda: (1, "HEARTBEAT") in self.last and (2, "HEARTBEAT") in self.last
                  and self.config() is not None, 60, "both Cobots and the companion", wall_s=90)  # fmt: skip

    def dock(self) -> None:
        """The top (sysid 1) takes off, the base (2) stays on the ground; dock, leading IMU 1."""
        self.command(1, 1, d.MAV_CMD_COMPONENT_ARM_DISARM, 1)
        self.command(1, 1, d.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, math.nan, math.nan, math.nan, math.nan)
        self.wait(lambda: self.alt_m(1) > 2.0, 30, "top airborne")
        result = self.command_acked(COMPANION, loader.CMD_SET_CONFIGURATION, PairConfig.DOCKED, 2, 1, 1)
        assert result == d.MAV_RESULT_ACCEPTED, self.texts[-5:]
        self.wait(lambda: self.config() == PairConfig.DOCKED, 90, "DOCKED")
        self.pump(0.3)

    def roll(self, distance_m: float, rate_rad_s: float) -> None:
        result = self.command_acked(COMPANION, loader.CMD_ROLL_DISTANCE, distance_m, rate_rad_s)
        assert result == d.MAV_RESULT_ACCEPTED, self.texts[-5:]
        self.wait(lambda: self.config() == PairConfig.ROLLING, 5, "ROLLING")
