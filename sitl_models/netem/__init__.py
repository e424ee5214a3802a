"""Fault injection for MAVLink over UDP: a seeded impairment model and a proxy that applies it.

``Impairment`` (``model.py``) is pure: datagrams in with their arrival time, out when due, every
loss counted. ``NetemProxy`` / ``ProxyLoop`` (``proxy.py``) put it between a UDP client and a
target; ``shapeshifter netem`` (``cli.py``) runs it as a process. Docs: docs/reliability.md.
"""

from __future__ import annotations

from .model import DirectionCounters, Impairment, Release
from .proxy import Address, Delivery, NetemProxy, ProxyLoop, ProxySockets, open_sockets, parse_address
from .settings import DIRECTIONS, Direction, NetemSettings, NetemSettingsError, directions_of

__all__ = [
    "DIRECTIONS",
    "Address",
    "Delivery",
    "Direction",
    "DirectionCounters",
    "Impairment",
    "NetemProxy",
    "NetemSettings",
    "NetemSettingsError",
    "ProxyLoop",
    "ProxySockets",
    "Release",
    "directions_of",
    "open_sockets",
    "parse_address",
]
