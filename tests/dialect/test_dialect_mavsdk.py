"""Dialect messages survive a round trip through a real MAVSDK (the ``mavsdk`` 4.1 native binding).

MAVSDK listens as the companion does (``udpin://127.0.0.1:PORT``, a free port); a pymavlink peer plays
the autopilot: HEARTBEAT (quadrotor, PX4) at 10 Hz, a COMMAND_ACK for every COMMAND_LONG. MAVSDK
loads ``shapeshifter.xml`` through ``MavlinkDirect.load_custom_xml`` (as shipped: libmav ignores the
``<include>``, common.xml is built in), receives every dialect vector from the peer and sends every
vector back; pymavlink decodes what MAVSDK sent. No mocks: two real MAVLink stacks on UDP.

What MAVSDK 4.1 does that callers must know (each pinned by a test below):

* ``fields_json`` carries NaN and +-inf as ``null``, and ``null`` goes out as NaN: infinities do
  not survive MAVSDK (NaN does).
* A message whose ``target_system`` is not MAVSDK's own is not delivered to subscribers.
* ``send_message`` checks the message name (``INVALID_MESSAGE``) but not the field values: a bad
  or unknown field is logged as a warning and sent as zero, with SUCCESS returned.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import math
import socket
import threading
import time
from collections.abc import AsyncIterator, Awaitable, Callable
from typing import Any

import pytest
from mavsdk.asyncio import Configuration, Mavsdk
from mavsdk.asyncio.exceptions import MavsdkConnectionError
from mavsdk.asyncio.plugins.mavlink_direct import MavlinkDirectAsync, MavlinkDirectError, MavlinkMessage
from vectors import Vector, f32, field_mismatches, load_vectors

from mavlink_dialect import loader

MAVSDK_SYSID, MAVSDK_COMPID = 245, 190  # a ground station / companion
PEER_SYSID, PEER_COMPID = 1, 1  # the autopilot (PX4 SITL instance 0)
VECTORS = load_vectors()
DIALECT_NAMES = {v.message for v in VECTORS}
SCENARIO_TIMEOUT_S = 30.0
pytestmark = pytest.mark.timeout(60)


class AutopilotPeer:
    """A pymavlink autopilot on a real UDP socket, run by a thread until ``close``.

    Sends HEARTBEAT at 10 Hz, answers each COMMAND_LONG with COMMAND_ACK (DENIED for the command
    ids in ``deny``, ACCEPTED for dialect commands, UNSUPPORTED for the rest) and keeps every
    message it receives.
    """

    def __init__(self, mavsdk_port: int, deny: frozenset[int] = frozenset()) -> None:
        self.conn = loader.mavlink_connection(f"udpout:127.0.0.1:{mavsdk_port}",
                                              source_system=PEER_SYSID, source_component=PEER_COMPID)
        self.deny = deny
        self.received: list[Any] = []
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="autopilot-peer", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        mav = self.conn.mav
        next_heartbeat = 0.0
        while not self._stop.is_set():
            now = time.monotonic()
            with self._lock:
                if now >= next_heartbeat:
                    next_heartbeat = now + 0.1
                    mav.heartbeat_send(loader.mavlink.MAV_TYPE_QUADROTOR, loader.mavlink.MAV_AUTOPILOT_PX4,
                                       0, 0, loader.mavlink.MAV_STATE_STANDBY)
                msg = self.conn.recv_msg()
                if msg is not None and msg.get_type() != "BAD_DATA":
                    self.received.append(msg)
                    if msg.get_type() == "COMMAND_LONG" and msg.target_system == PEER_SYSID:
                        mav.command_ack_send(msg.command, self._result(msg.command), 0, 0,
                                             msg.get_srcSystem(), msg.get_srcComponent())
            if msg is None:
                time.sleep(0.002)

    def _result(self, command: int) -> int:
        if command in self.deny:
            return int(loader.mavlink.MAV_RESULT_DENIED)
        if command in loader.DIALECT_COMMAND_IDS:
            return int(loader.mavlink.MAV_RESULT_ACCEPTED)
        return int(loader.mavlink.MAV_RESULT_UNSUPPORTED)

    def send(self, v: Vector) -> None:
        with self._lock:
            getattr(self.conn.mav, f"{v.message.lower()}_send")(**v.fields)

    def of_type(self, *names: str) -> list[Any]:
        with self._lock:
            return [m for m in self.received if m.get_type() in names]

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        self.conn.close()


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextlib.asynccontextmanager
async def mavsdk_with_peer(deny: frozenset[int] = frozenset(),
                           load_xml: bool = True) -> AsyncIterator[tuple[MavlinkDirectAsync, AutopilotPeer]]:
    """MAVSDK listening on a free UDP port, the peer sending to it, the autopilot discovered."""
    sdk = Mavsdk(Configuration.create_manual(MAVSDK_SYSID, MAVSDK_COMPID, True))
    peer: AutopilotPeer | None = None
    try:
        for attempt in range(5):  # the port is free when chosen; another process may take it first
            port = _free_udp_port()
            try:
                await sdk.add_any_connection(f"udpin://127.0.0.1:{port}")
                break
            except MavsdkConnectionError:
                if attempt == 4:
                    raise
        peer = AutopilotPeer(port, deny)
        system = await sdk.first_autopilot(timeout_s=10.0)
        assert system is not None, "MAVSDK did not discover the pymavlink autopilot"
        assert await system.get_system_id() == PEER_SYSID
        direct = MavlinkDirectAsync(system)
        if load_xml:
            await direct.load_custom_xml(loader.dialect_xml_text())
        yield direct, peer
    finally:
        if peer is not None:
            peer.close()
        sdk.destroy()


def run(scenario: Callable[[], Awaitable[None]]) -> None:
    async def bounded() -> None:
        await asyncio.wait_for(scenario(), SCENARIO_TIMEOUT_S)

    asyncio.run(bounded())


async def until(predicate: Callable[[], bool], timeout_s: float = 5.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            return
        await asyncio.sleep(0.02)


def retargeted(v: Vector, sysid: int, compid: int) -> Vector:
    """``v`` addressed to (sysid, compid) if it has target fields (routing, not payload)."""
    fields = dict(v.fields)
    if "target_system" in fields:
        fields.update(target_system=sysid, target_component=compid)
    return Vector(v.id, v.sysid, v.compid, v.seq, v.message, fields)


def as_mavsdk_json(fields: dict[str, Any]) -> dict[str, Any]:
    """What MAVSDK's JSON carries: non-finite floats as null (None)."""
    def one(x: Any) -> Any:
        if isinstance(x, list):
            return [one(y) for y in x]
        return None if isinstance(x, float) and not math.isfinite(x) else x

    return {k: one(x) for k, x in fields.items()}


def on_wire_after_mavsdk(fields: dict[str, Any]) -> dict[str, Any]:
    """What arrives after MAVSDK sent ``as_mavsdk_json(fields)``: float32, null as NaN."""
    def one(x: Any) -> Any:
        if isinstance(x, list):
            return [one(y) for y in x]
        if isinstance(x, float):
            return f32(x) if math.isfinite(x) else math.nan
        return x

    return {k: one(x) for k, x in fields.items()}


def test_mavsdk_receives_every_dialect_vector_from_the_autopilot() -> None:
    async def scenario() -> None:
        async with mavsdk_with_peer() as (direct, peer):
            inbox: list[MavlinkMessage] = []
            stream = direct.subscribe_message("")

            async def collect() -> None:
                async for m in stream:
                    if m.message_name in DIALECT_NAMES:
                        inbox.append(m)

            task = asyncio.create_task(collect())
            await asyncio.sleep(0.2)
            stranger = retargeted(next(v for v in VECTORS if v.message == "SHAPESHIFTER_ROLL_SETPOINT"), 7, 1)
            peer.send(stranger)  # addressed to another system: MAVSDK must not deliver it
            sent = [retargeted(v, MAVSDK_SYSID, MAVSDK_COMPID) for v in VECTORS]
            for v in sent:
                peer.send(v)
                await asyncio.sleep(0.01)
            await until(lambda: len(inbox) >= len(sent))
            task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await task
            assert [m.message_name for m in inbox] == [v.message for v in sent]
            for v, m in zip(sent, inbox, strict=True):
                assert (m.system_id, m.component_id) == (PEER_SYSID, PEER_COMPID)
                got = json.loads(m.fields_json)
                assert got["message_id"] == getattr(loader.mavlink, f"MAVLINK_MSG_ID_{v.message}")
                assert field_mismatches(as_mavsdk_json(v.fields), got) == [], v.id

    run(scenario)


def test_mavsdk_sends_every_dialect_vector_that_pymavlink_decodes() -> None:
    async def scenario() -> None:
        async with mavsdk_with_peer() as (direct, peer):
            sent = [retargeted(v, PEER_SYSID, PEER_COMPID) for v in VECTORS]
            for v in sent:
                await direct.send_message(MavlinkMessage(
                    v.message, MAVSDK_SYSID, MAVSDK_COMPID, v.fields.get("target_system", 0),
                    v.fields.get("target_component", 0), json.dumps(as_mavsdk_json(v.fields))))

            def arrived() -> list[Any]:
                return [m for m in peer.of_type(*DIALECT_NAMES)
                        if m.get_type() != "COMMAND_LONG" or m.command in loader.DIALECT_COMMAND_IDS]

            await until(lambda: len(arrived()) >= len(sent))
            got = arrived()
            assert [m.get_type() for m in got] == [v.message for v in sent]
            for v, m in zip(sent, got, strict=True):
                assert (m.get_srcSystem(), m.get_srcComponent()) == (MAVSDK_SYSID, MAVSDK_COMPID)
                decoded = {name: getattr(m, name) for name in v.fields}
                assert field_mismatches(on_wire_after_mavsdk(v.fields), decoded) == [], v.id

    run(scenario)


def test_mavsdk_commands_get_the_autopilots_ack() -> None:
    denied = loader.CMD_ROLL_DISTANCE
    commands = [retargeted(v, PEER_SYSID, PEER_COMPID) for v in VECTORS if v.message == "COMMAND_LONG"]
    assert {v.fields["command"] for v in commands} == set(loader.DIALECT_COMMAND_IDS)

    async def scenario() -> None:
        async with mavsdk_with_peer(deny=frozenset({denied})) as (direct, peer):
            for v in commands:
                ack = await direct.send_command(MavlinkMessage(
                    "COMMAND_LONG", MAVSDK_SYSID, MAVSDK_COMPID, PEER_SYSID, PEER_COMPID,
                    json.dumps(as_mavsdk_json(v.fields))))
                fields = json.loads(ack.fields_json)
                assert ack.message_name == "COMMAND_ACK"
                assert fields["command"] == v.fields["command"]
                want = loader.mavlink.MAV_RESULT_DENIED if v.fields["command"] == denied else 0
                assert fields["result"] == want
            got = [m for m in peer.of_type("COMMAND_LONG") if m.command in loader.DIALECT_COMMAND_IDS]
            assert [m.command for m in got] == [v.fields["command"] for v in commands]
            assert [m.param1 for m in got] == [v.fields["param1"] for v in commands]

    run(scenario)


def test_mavsdk_refuses_unknown_messages_and_unparsable_xml() -> None:
    vector = next(v for v in VECTORS if v.message == "SHAPESHIFTER_DOCK_STATUS")
    message = MavlinkMessage(vector.message, MAVSDK_SYSID, MAVSDK_COMPID, 0, 0, json.dumps(vector.fields))

    async def scenario() -> None:
        async with mavsdk_with_peer(load_xml=False) as (direct, peer):
            with pytest.raises(MavlinkDirectError, match="INVALID_MESSAGE"):
                await direct.send_message(message)  # the dialect is not loaded yet
            with pytest.raises(MavlinkDirectError):
                await direct.load_custom_xml("<mavlink><messages><message id='54199' name='X'>")
            await direct.load_custom_xml(loader.dialect_xml_text())
            with pytest.raises(MavlinkDirectError, match="INVALID_MESSAGE"):
                await direct.send_message(MavlinkMessage("SHAPESHIFTER_NO_SUCH", 0, 0, 0, 0, "{}"))
            await direct.send_message(message)
            await until(lambda: bool(peer.of_type(vector.message)))
            assert peer.of_type(vector.message)[0].holding_force_n == vector.fields["holding_force_n"]

    run(scenario)


def test_mavsdk_sends_bad_field_values_as_zero_so_callers_must_validate() -> None:
    """Pins a MAVSDK 4.1 limitation: no field validation in send_message (see module doc)."""
    async def scenario() -> None:
        async with mavsdk_with_peer() as (direct, peer):
            bad = json.dumps({"time_usec": "soon", "partner_sysid": 2, "no_such_field": 1})
            await direct.send_message(MavlinkMessage("SHAPESHIFTER_DOCK_STATUS", 0, 0, 0, 0, bad))
            await until(lambda: bool(peer.of_type("SHAPESHIFTER_DOCK_STATUS")))
            msg = peer.of_type("SHAPESHIFTER_DOCK_STATUS")[0]
            assert msg.time_usec == 0
            assert msg.partner_sysid == 2

    run(scenario)
