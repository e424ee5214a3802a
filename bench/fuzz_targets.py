"""The receiving endpoints ``bench/fuzz.py`` feeds, each behind one face: ``feed(data)``, ``check()``.

Every target is the project's own code on its real input path: datagrams through a real UDP socket
into the SITL vehicle's API and GCS links (``sitl_models.cli.build``, the loop's ``poll``), into the
companion's Cobot and GCS links (``Companion.poll``) and over a pseudo-terminal into its serial link,
into the GCS (``FrameDecoder``, and ``GcsSession.ingest``: fleet, tracks, recorder, tlog), a
corrupted ``.tlog`` into ``replay_tlog``, and mission file bytes into ``load_mission``.

``feed`` raises :class:`CrashError` for a failure the endpoint counted as its own (the vehicle's
``handler_error``, the GCS loop's errors, a physics state gone non-finite) and lets any exception
that escaped the endpoint through; input the endpoint refuses as designed (``TlogError``,
``MissionError``) is not a crash. ``check`` sends valid traffic after the fuzzing and raises if it
does not get through.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import math
import os
import pty
import random
import socket
import tempfile
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from mavlink_dialect import forge
from mavlink_dialect.generated import shapeshifter as d
from mavlink_dialect.loader import new_codec

ROOT = Path(__file__).resolve().parent.parent
SCRATCH = "/dev/shm" if os.path.isdir("/dev/shm") else None  # replay and mission files: in memory
Address = tuple[str, int]


class CrashError(RuntimeError):
    """The endpoint failed on an input, or valid traffic did not get through after the fuzzing."""


def _udp() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
    s.setblocking(False)
    return s


def _drain(sock: socket.socket) -> list[bytes]:
    out = []
    while True:
        try:
            out.append(sock.recv(65535))
        except (BlockingIOError, ConnectionRefusedError):
            return out


def _decoded(datagrams: list[bytes]) -> list[Any]:
    codec = new_codec(0, 0)
    msgs: list[Any] = []
    for data in datagrams:
        msgs += codec.parse_buffer(data) or []
    return [m for m in msgs if m.get_type() != "BAD_DATA"]


class Target:
    """One receiving endpoint."""

    name = "target"

    def feed(self, data: bytes) -> None:
        raise NotImplementedError

    def check(self) -> None:
        """Valid traffic after the fuzzing still gets through (raises :class:`CrashError` if not)."""

    def seeds(self) -> list[bytes]:
        """Valid inputs of this endpoint to start mutating from."""
        return []

    def mutate(self, rng: random.Random, seeds: list[bytes]) -> bytes:
        return forge.fuzz_input(rng, seeds)

    def close(self) -> None:
        pass


# ----------------------------------------------------------------------------- SITL vehicle


class VehicleTarget(Target):
    """Datagrams into Cobot 0's API link (``api``) or GCS link (``gcs``) of a two-Cobot SITL built
    by ``sitl_models.cli.build`` (world, vehicles, bound sockets, loop), handled by the loop's
    ``poll``; the world ticks every ``tick_every`` inputs, so that what the fuzzed messages
    commanded (arming, modes, setpoints, parameters, motor commands) runs through the vehicle and
    the physics, whose state must stay finite."""

    def __init__(self, which: str, tick_every: int = 50) -> None:
        from sitl_models.cli import add_arguments, build

        self.name = f"sitl_{which}"
        self.sender = _udp()
        port = str(self.sender.getsockname()[1])
        parser = argparse.ArgumentParser()
        add_arguments(parser)
        args = parser.parse_args(
            ["--speed", "0", "--api-bind-ports", "0,0", "--gcs-bind-ports", "0,0",
             "--api-remote-ports", f"{port},{port}", "--gcs-remote-port", port]
        )  # fmt: skip
        self.world, self.vehicles, self.loop = build(args)
        v = self.vehicles[0]
        link = v.api if which == "api" else v.gcs
        assert link is not None
        self.vehicle, self.link = v, link
        self.dest: Address = ("127.0.0.1", link.local_port)
        self.tick_every = tick_every
        self.n = 0

    def seeds(self) -> list[bytes]:
        mav = new_codec(255, 190)
        nan = math.nan
        msgs = [
            mav.heartbeat_encode(d.MAV_TYPE_GCS, d.MAV_AUTOPILOT_INVALID, 0, 0, 0),
            mav.command_long_encode(1, 1, d.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0),
            mav.command_long_encode(1, 1, d.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, nan, nan, nan, 3),
            mav.command_long_encode(1, 1, d.MAV_CMD_DO_SET_MODE, 0, 1, 6, 0, 0, 0, 0, 0),
            mav.command_int_encode(1, 1, 0, d.MAV_CMD_DO_REPOSITION, 0, 0, -1, 1, 0, nan, 0, 0, 10),
            mav.param_set_encode(1, 1, b"MPC_XY_VEL_MAX", 2.0, d.MAV_PARAM_TYPE_REAL32),
            mav.param_request_read_encode(1, 1, b"SIM_MOTOR_TO", -1),
            mav.set_position_target_local_ned_encode(0, 1, 1, 1, 0x9F8, 0, 0, -2, 0, 0, 0, 0, 0, 0, 0, 0),
            mav.set_attitude_target_encode(0, 1, 1, 0, [1, 0, 0, 0], 0, 0, 0, 0.5),
            mav.shapeshifter_motor_command_encode(1, 1, 0, 1, [100.0] * 4, 0),
            mav.set_mode_encode(1, 1, 6 << 16),
            mav.timesync_encode(0, 123),
            mav.ping_encode(1, 2, 0, 0),
        ]
        return [forge.message_frame(m, i, 255, 190) for i, m in enumerate(msgs)]

    def feed(self, data: bytes) -> None:
        before = self.vehicle.counters["handler_error"]
        self.sender.sendto(data, self.dest)
        self.loop.poll(0.0)
        self.n += 1
        if self.n % self.tick_every == 0:
            self.loop.tick()
            _drain(self.sender)
            self._physics_finite()
        if self.vehicle.counters["handler_error"] != before:
            raise CrashError(f"{self.name}: the vehicle's handler raised on {data[:80].hex()}")

    def _physics_finite(self) -> None:
        for i in range(len(self.vehicles)):
            st = self.world.cobot_state(i)
            if not all(math.isfinite(x) for x in (*st.p_ned_m, *st.v_ned_m_s)):
                raise CrashError(f"{self.name}: Cobot {i} state not finite: {st.p_ned_m} {st.v_ned_m_s}")

    def check(self) -> None:
        """A PING request is answered."""
        _drain(self.sender)
        ping = new_codec(255, 190).ping_encode(777, 9, 0, 0)
        self.sender.sendto(forge.message_frame(ping, 0, 255, 190), self.dest)
        for _ in range(50):
            self.loop.poll(0.01)
            if any(m.get_type() == "PING" and m.time_usec == 777 for m in _decoded(_drain(self.sender))):
                return
        raise CrashError(f"{self.name}: no PING answer after the fuzzing")

    def close(self) -> None:
        for v in self.vehicles:
            for lk in v.links:
                lk.close()
        self.sender.close()


# ----------------------------------------------------------------------------- companion


class CompanionTarget(Target):
    """Datagrams into the companion's link to Cobot 0 (``cobot``) or to the GCS (``gcs``), or bytes
    over a pseudo-terminal into a serial link to Cobot 0 (``serial``: ``/dev/pts/N,115200``, the
    hardware path), the companion in-process on the wall clock (``Companion.poll``)."""

    def __init__(self, which: str) -> None:
        from companion.airframe.loader import load_airframe
        from companion.bridge.links import UdpLink, open_link
        from companion.mainloop import Companion, WallClock
        from companion.settings import CompanionSettings

        self.name = f"companion_{which}"
        self.which = which
        self.gcs = _udp()
        self.vehicle = _udp()
        self.pty_master: int | None = None
        if which == "serial":
            master, slave = pty.openpty()
            cobot0 = open_link(f"{os.ttyname(slave)},115200", "cobot0")
            os.close(slave)
            os.set_blocking(master, False)
            self.pty_master = master
        else:
            cobot0 = open_link("udpin:127.0.0.1:0", "cobot0")
        cobot1 = open_link("udpin:127.0.0.1:0", "cobot1")
        gcs_link = open_link(f"udpout:127.0.0.1:{self.gcs.getsockname()[1]}", "gcs")
        assert isinstance(gcs_link, UdpLink)
        cfg = load_airframe("titan")
        self.companion = Companion([cobot0, cobot1], gcs_link, cfg, CompanionSettings(), WallClock())
        self.cobot_addr: Address = cobot0.local_address if isinstance(cobot0, UdpLink) else ("", 0)
        self.gcs_link_addr: Address = gcs_link.local_address

    def seeds(self) -> list[bytes]:
        if self.which == "gcs":
            mav = new_codec(255, 190)
            cfg_cmd, roll_cmd = d.MAV_CMD_SHAPESHIFTER_SET_CONFIGURATION, d.MAV_CMD_SHAPESHIFTER_ROLL_DISTANCE
            msgs = [
                mav.heartbeat_encode(d.MAV_TYPE_GCS, d.MAV_AUTOPILOT_INVALID, 0, 0, 0),
                mav.command_long_encode(191, 191, cfg_cmd, 0, 2, 2, 1, 1, 0, 0, 0),
                mav.command_int_encode(191, 191, 0, cfg_cmd, 0, 0, 0, 2, 1, 1, 0, 0, 0),
                mav.command_long_encode(191, 191, roll_cmd, 0, 1, 1, 0, 0, 0, 0, 0),
                mav.shapeshifter_roll_setpoint_encode(191, 191, 0, 0.0, 1.0, 0.0),
                mav.command_long_encode(1, 1, d.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0),
            ]
            return [forge.message_frame(m, i, 255, 190) for i, m in enumerate(msgs)]
        mav = new_codec(1, 1)
        msgs = [
            mav.heartbeat_encode(d.MAV_TYPE_QUADROTOR, d.MAV_AUTOPILOT_PX4, 129, 6 << 16, d.MAV_STATE_ACTIVE),
            mav.highres_imu_encode(1000, 0, 0, -1.35, 0, 0.1, 0, 0, 0, 0, 0, 0, 0, 0, 0),
            mav.shapeshifter_dock_status_encode(1000, [1, 1], [1, 1], [90, 90], 2, 1, 0),
            mav.command_ack_encode(d.MAV_CMD_SHAPESHIFTER_PEM, 0, 0, 0, 191, 191),
            mav.timesync_encode(0, 5),
            mav.timesync_encode(7, 5),
            mav.local_position_ned_encode(0, 1, 2, -3, 0, 0, 0),
            mav.global_position_int_encode(0, 1, 2, 3, 4, 0, 0, 0, 0),
            mav.extended_sys_state_encode(0, d.MAV_LANDED_STATE_ON_GROUND),
            mav.sys_status_encode(0, 0, 0, 0, 11000, 0, 80, 0, 0, 0, 0, 0, 0),
            mav.statustext_encode(4, b"x" * 50, 3, 0),
        ]
        return [forge.message_frame(m, i, 1, 1) for i, m in enumerate(msgs)]

    def _to_cobot_link(self, data: bytes) -> None:
        if self.pty_master is not None:
            with contextlib.suppress(BlockingIOError):
                os.write(self.pty_master, data[:4096])
        else:
            self.vehicle.sendto(data, self.cobot_addr)

    def _drain_all(self) -> list[bytes]:
        got = _drain(self.gcs)
        _drain(self.vehicle)
        if self.pty_master is not None:
            try:
                while os.read(self.pty_master, 65536):
                    pass
            except (BlockingIOError, OSError):
                pass
        return got

    def feed(self, data: bytes) -> None:
        if self.which == "gcs":
            self.gcs.sendto(data, self.gcs_link_addr)
        else:
            self._to_cobot_link(data)
        self.companion.poll(0.0)
        self._drain_all()

    def check(self) -> None:
        """A HEARTBEAT of Cobot 1 reaches the GCS; a command to the companion is answered."""
        for _ in range(5):
            self.companion.poll(0.01)
        self._drain_all()
        hb = forge.message_frame(
            new_codec(1, 1).heartbeat_encode(d.MAV_TYPE_QUADROTOR, d.MAV_AUTOPILOT_PX4, 0, 0, 0), 7, 1, 1
        )
        cmd = new_codec(255, 190).command_long_encode(191, 191, 31999, 0, 0, 0, 0, 0, 0, 0, 0)
        self.gcs.sendto(forge.message_frame(cmd, 0, 255, 190), self.gcs_link_addr)
        got: list[Any] = []
        for _ in range(50):
            # A byte stream may hold the header of a frame whose length lied until enough bytes
            # came: a vehicle streams, so the heartbeat is sent until it is through.
            self._to_cobot_link(hb)
            self.companion.poll(0.01)
            got += _decoded(self._drain_all())
            hb_ok = any(
                m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 1 and m.get_seq() == 7 for m in got
            )
            ack_ok = any(m.get_type() == "COMMAND_ACK" and m.command == 31999 for m in got)
            if hb_ok and ack_ok:
                return
        raise CrashError(f"{self.name}: valid traffic did not get through after the fuzzing")

    def close(self) -> None:
        self.companion.close()
        if self.pty_master is not None:
            os.close(self.pty_master)
        self.gcs.close()
        self.vehicle.close()


# ----------------------------------------------------------------------------- GCS


def _gcs_recorder(fleet: Any = None, counters: Any = None) -> Any:
    from companion.airframe.loader import load_airframe
    from gcs.app import GcsOptions, new_recorder

    return new_recorder(load_airframe("titan"), GcsOptions(), fleet=fleet, counters=counters)


class GcsDecoderTarget(Target):
    """The GCS's ``FrameDecoder`` alone, without (``gcs_decoder``) and with a signing key (the
    GCS link's ``LinkSigning``: unsigned, forged and stale frames are refused and counted)."""

    def __init__(self, signed: bool) -> None:
        from gcs.link.decode import FrameDecoder
        from mavlink_dialect.signing import LinkSigning, SigningState

        self.name = "gcs_decoder_signed" if signed else "gcs_decoder"
        self.key = bytes(range(32)) if signed else None
        self._signer = LinkSigning(self.key, 1, SigningState(None)) if self.key is not None else None
        self.decoder = FrameDecoder(LinkSigning(self.key, 0, SigningState(None)) if self.key else None)

    def seeds(self) -> list[bytes]:
        mav = new_codec(1, 1)
        frames = [forge.message_frame(mav.heartbeat_encode(2, 12, 0, 0, 0), i, 1, 1) for i in range(3)]
        if self._signer is None:
            return frames
        return [f for f in (self._signer.sign(x) for x in frames) if f is not None]

    def feed(self, data: bytes) -> None:
        self.decoder.decode(data)

    def check(self) -> None:
        """A valid (signed, with the key) HEARTBEAT is decoded."""
        frame = forge.message_frame(new_codec(1, 1).heartbeat_encode(2, 12, 0, 0, 0), 9, 1, 1)
        if self._signer is not None:
            signed = self._signer.sign(frame)
            assert signed is not None
            frame = signed
        got = self.decoder.decode(frame)
        if [m.get_type() for m in got] != ["HEARTBEAT"]:
            raise CrashError(f"{self.name}: a valid HEARTBEAT was not decoded after the fuzzing: {got}")


class GcsSessionTarget(Target):
    """``GcsSession.ingest`` (decoder, fleet, tracks, events, energy estimate, recorder, tlog), the
    recorder ticking every 100 inputs; afterwards the session's own I/O thread must take a
    HEARTBEAT from its socket."""

    name = "gcs_session"

    def __init__(self) -> None:
        from gcs.link.udp import open_link
        from gcs.recording.tlog import TlogWriter
        from gcs.session.session import GcsSession

        self.tmp = tempfile.TemporaryDirectory(prefix="fuzz-gcs-", dir=SCRATCH)
        self.link = open_link("udpin:127.0.0.1:0")
        tlog = TlogWriter(Path(self.tmp.name) / "fuzz.tlog")
        self.session = GcsSession(self.link, _gcs_recorder, tlog=tlog)
        self.n = 0
        self.t_us = 1_700_000_000_000_000

    def feed(self, data: bytes) -> None:
        self.t_us += 1000
        self.session.ingest(data, self.t_us, ("127.0.0.1", 9))
        self.n += 1
        if self.n % 100 == 0:
            self.session.sink.tick(self.t_us * 1e-6)

    def check(self) -> None:
        s = self.session.start()
        sock = _udp()
        try:
            hb = new_codec(77, 1).heartbeat_encode(d.MAV_TYPE_QUADROTOR, d.MAV_AUTOPILOT_PX4, 0, 0, 0)
            sock.sendto(forge.message_frame(hb, 0, 77, 1), ("127.0.0.1", self.link.local_address[1]))
            heard = s.wait_until(
                lambda f: 77 in f.cobots and f.cobots[77].heartbeats > 0, math.inf, wall_timeout_s=5.0
            )
            if not heard or s.loop_errors:
                raise CrashError(f"{self.name}: a HEARTBEAT did not get through ({s.last_error})")
        finally:
            sock.close()

    def close(self) -> None:
        self.session.close()
        self.tmp.cleanup()


class ReplayTarget(Target):
    """A ``.tlog`` of 40 valid frames, corrupted (its bytes, record timestamps, inserted garbage),
    into ``replay_tlog``; ``TlogError`` is its designed refusal."""

    name = "replay"

    def __init__(self, records: int = 40, seed: int = 0) -> None:
        from gcs.recording.replay import replay_tlog
        from gcs.recording.tlog import TlogError

        self._replay, self._error = replay_tlog, TlogError
        self.tmp = tempfile.TemporaryDirectory(prefix="fuzz-tlog-", dir=SCRATCH)
        self.path = Path(self.tmp.name) / "in.tlog"
        rng = random.Random(seed)
        t_us = 1_700_000_000_000_000
        out = bytearray()
        self.records = records
        for _ in range(records):
            t_us += rng.randrange(1, 20_000)
            out += t_us.to_bytes(8, "big") + forge.random_frame(rng, v1=False, sysid=rng.choice(forge.SYSIDS))
        self.valid = bytes(out)
        self.recorder = _gcs_recorder()

    def seeds(self) -> list[bytes]:
        return [self.valid]

    def mutate(self, rng: random.Random, seeds: list[bytes]) -> bytes:
        return tlog_mutate(rng, rng.choice(seeds))

    def feed(self, data: bytes) -> None:
        self.path.write_bytes(data)
        with contextlib.suppress(self._error):
            self._replay(self.path, self.recorder)

    def check(self) -> None:
        """The valid tlog replays whole into a new recording."""
        self.path.write_bytes(self.valid)
        stats = self._replay(self.path, _gcs_recorder())
        if stats.records != self.records or stats.messages != self.records:
            raise CrashError(
                f"replay: the valid tlog gave {stats.records} records, {stats.messages} messages"
            )

    def close(self) -> None:
        self.tmp.cleanup()


def tlog_mutate(rng: random.Random, data: bytes) -> bytes:
    """A tlog changed in a record's timestamp (0, all ones, random), by inserted garbage, or in its
    bytes (any frame mutation applied to the whole file)."""
    r = rng.random()
    b = bytearray(data)
    if r < 0.25 and len(b) > 8:
        i = rng.randrange(0, len(b) - 8)
        b[i : i + 8] = rng.choice((bytes(8), b"\xff" * 8, rng.randbytes(8)))
        return bytes(b)
    if r < 0.35:
        cut = rng.randrange(len(b) + 1)
        return bytes(b[:cut] + rng.randbytes(rng.randint(0, 30)) + b[cut:])
    return forge.mutate(rng, data)


# ----------------------------------------------------------------------------- mission files

MISSION_PATH = ROOT / "gcs" / "missions" / "titan_demo.toml"
_ODD_VALUES: tuple[Any, ...] = (
    "", "x", "1e999", "nan", -1, 0, 10**30, -(10**30), 1.5, math.nan, math.inf, -math.inf, True,
    [], [1, "a"], {}, {"a": 1}, "armed(", "alt(1) >", "heard(9) and", "config() == 'NOPE'",
)  # fmt: skip
_STEP_KEYS = ("name", "command", "args", "kwargs", "until", "timeout_s", "retry_s", "optional", "zz")


def _odd(rng: random.Random) -> Any:
    return copy.deepcopy(rng.choice(_ODD_VALUES))


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        return ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f'"{k}" = {_toml_value(x)}' for k, x in v.items()) + " }"
    raise TypeError(type(v))


def toml_text(doc: dict[str, Any]) -> str:
    """A mission document back as TOML (top-level values, tables, arrays of tables)."""
    head: list[str] = []
    lines: list[str] = []
    for key, val in doc.items():
        if isinstance(val, list) and val and all(isinstance(x, dict) for x in val):
            for item in val:
                lines.append(f'[["{key}"]]')
                lines += [f'"{k}" = {_toml_value(x)}' for k, x in item.items()]
        elif isinstance(val, dict):
            lines.append(f'["{key}"]')
            lines += [f'"{k}" = {_toml_value(x)}' for k, x in val.items()]
        else:
            head.append(f'"{key}" = {_toml_value(val)}')
    return "\n".join(head + lines) + "\n"


def mission_mutate(rng: random.Random, text: bytes) -> bytes:
    """A mission file changed in its structure (values of any type, keys removed or added, steps
    duplicated) or in its bytes (then usually no longer TOML, or not UTF-8)."""
    if rng.random() < 0.3:
        return forge.mutate(rng, text, rng.choice(("bit_flips", "truncate", "random_bytes", "glued")))
    try:
        doc = tomllib.loads(text.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError):
        doc = tomllib.loads(MISSION_PATH.read_text(encoding="utf-8"))
    for _ in range(rng.randint(1, 4)):
        r = rng.random()
        steps = doc.get("step")
        if r < 0.1:
            doc[rng.choice(("mission", "step"))] = _odd(rng)
        elif r < 0.2 and isinstance(doc.get("mission"), dict):
            doc["mission"][rng.choice(("name", "timeout_s"))] = _odd(rng)
        elif isinstance(steps, list) and steps and isinstance(steps[0], dict):
            step = rng.choice(steps)
            if not isinstance(step, dict):
                continue
            key = rng.choice(_STEP_KEYS)
            if rng.random() < 0.15:
                step.pop(key, None)
            elif key == "args" and rng.random() < 0.5:
                step["args"] = [_odd(rng) for _ in range(rng.randint(0, 5))]
            elif key == "kwargs" and rng.random() < 0.5:
                step["kwargs"] = {rng.choice(("alt_m", "rate_rad_s", "base", "q", "")): _odd(rng)}
            elif key == "command" and rng.random() < 0.5:
                from gcs.operator.commands import COMMANDS

                step["command"] = rng.choice(sorted(COMMANDS))
            else:
                step[key] = _odd(rng)
            if rng.random() < 0.05:
                steps.append(dict(step))
    return toml_text(doc).encode("utf-8")


class MissionTarget(Target):
    """Mission file bytes into ``load_mission`` (``MissionError`` is its designed refusal)."""

    name = "mission"

    def __init__(self) -> None:
        from gcs.operator.mission_file import MissionError, load_mission

        self._load, self._error = load_mission, MissionError
        self.tmp = tempfile.TemporaryDirectory(prefix="fuzz-mission-", dir=SCRATCH)
        self.path = Path(self.tmp.name) / "mission.toml"

    def seeds(self) -> list[bytes]:
        return [MISSION_PATH.read_bytes()]

    def mutate(self, rng: random.Random, seeds: list[bytes]) -> bytes:
        return mission_mutate(rng, rng.choice(seeds))

    def feed(self, data: bytes) -> None:
        self.path.write_bytes(data)
        with contextlib.suppress(self._error):
            self._load(self.path)

    def check(self) -> None:
        """The demo's mission still loads."""
        if not self._load(MISSION_PATH).steps:
            raise CrashError("mission: the demo mission has no steps after the fuzzing")

    def close(self) -> None:
        self.tmp.cleanup()


# ----------------------------------------------------------------------------- registry

TARGETS: dict[str, Callable[[], Target]] = {
    "sitl_api": lambda: VehicleTarget("api"),
    "sitl_gcs": lambda: VehicleTarget("gcs"),
    "companion_cobot": lambda: CompanionTarget("cobot"),
    "companion_gcs": lambda: CompanionTarget("gcs"),
    "companion_serial": lambda: CompanionTarget("serial"),
    "gcs_decoder": lambda: GcsDecoderTarget(False),
    "gcs_decoder_signed": lambda: GcsDecoderTarget(True),
    "gcs_session": GcsSessionTarget,
    "replay": ReplayTarget,
    "mission": MissionTarget,
}
