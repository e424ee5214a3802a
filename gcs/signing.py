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
from pathlib import Path
from typing import Any

EPOCH_2015_UNIX_S = 1420070400.0


def load_key(path: str | Path) -> bytes:
    """32 raw bytes, or 64 hex digits (whitespace ignored); ValueError says which rule failed."""
    data = Path(path).read_bytes()
    if len(data) == 32:
        return data
    try:
        key = bytes.fromhex(data.decode("ascii", errors="replace").strip())
    except ValueError:
        raise ValueError(f"{path}: a signing key is 32 raw bytes or 64 hex digits") from None
    if len(key) != 32:
        raise ValueError(f"{path}: a signing key is 32 bytes, got {len(key)}")
    return key


def enable_signing(codec: Any, key: bytes, *, sign_outgoing: bool) -> None:
    """Give a pymavlink codec the key: verify every incoming frame, sign outgoing ones if asked."""
    s = codec.signing
    s.secret_key = key
    s.sign_outgoing = sign_outgoing
    s.link_id = 0
    s.timestamp = int((time.time() - EPOCH_2015_UNIX_S) * 100_000)
    s.allow_unsigned_callback = None
