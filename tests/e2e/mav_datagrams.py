"""Reading a pymavlink UDP connection a whole datagram at a time.

pymavlink's ``recv_match`` / ``recv_msg`` read one datagram for each message they return and keep
the rest in the parser's buffer. The companion sends a loop pass's frames for the GCS in one
datagram (``companion/bridge/links.py``), so a reader that takes one message per datagram falls
behind: its buffer grows without bound (1.7 MB after 15 s of a roll, measured) and what it sees
lags the vehicles by more and more vehicle time, until a command's ack is heard after the wait for
it has run out. :func:`messages` parses every frame of every waiting datagram.
"""

from __future__ import annotations

import select
from typing import Any

MAX_DATAGRAMS = 500  # per call: the caller's other work is not starved by a flood


def messages(conn: Any, timeout_s: float) -> list[Any]:
    """Every message of the datagrams waiting on ``conn`` (a ``mavutil.mavudp``), after waiting
    up to ``timeout_s`` for the first; [] if none came. ``conn.recv`` keeps the peer for
    sending (udpin)."""
    out: list[Any] = []
    ready, _, _ = select.select([conn.port], [], [], max(0.0, timeout_s))
    if not ready:
        return out
    for _ in range(MAX_DATAGRAMS):
        data = conn.recv()
        if not data:
            break
        out.extend(conn.mav.parse_buffer(data) or [])
    return out
