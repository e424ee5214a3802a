"""MAVLink 2 signing of the GCS link (``--key FILE``), with pymavlink's own signing state.

The key is 32 bytes (a file of 32 raw bytes or 64 hex digits, as ``shapeshifter sitl --key`` and
``shapeshifter companion --key`` take it). Outgoing frames are signed (link id 0, timestamp in
10 us units since 2015-01-01, as pymavlink's ``setup_signing``); incoming frames must carry a valid
signature with a timestamp newer than the last of their stream, else they are rejected and counted
(``DecodeCounters.signature_rejected``). A tlog keeps the signed frames as received; replay decodes
them without the key (pymavlink checks signatures only when it has one).
"""

from __future__ import annotations

import time
from typing import Any

from mavlink_dialect.signing_key import load_key, unix_to_mavlink_ts

__all__ = ["enable_signing", "load_key"]


def enable_signing(codec: Any, key: bytes, *, sign_outgoing: bool) -> None:
    """Give a pymavlink codec the key: verify every incoming frame, sign outgoing ones if asked."""
    s = codec.signing
    s.secret_key = key
    s.sign_outgoing = sign_outgoing
    s.link_id = 0
    s.timestamp = unix_to_mavlink_ts(time.time())
    s.allow_unsigned_callback = None
