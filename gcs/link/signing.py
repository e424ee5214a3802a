"""MAVLink 2 signing of the GCS link (``--key FILE``), on raw frames (:mod:`mavlink_dialect.signing`).

The key is 32 bytes (a file of 32 raw bytes or 64 hex digits, ``shapeshifter keygen FILE``), the
same file as the SITL's and the companion's ``--key``/``--gcs-key``. Every frame the GCS sends is
signed with link id 0; a received frame is used only with a valid, fresh signature (unsigned ones
too with ``--accept-unsigned``; RADIO_STATUS, ADSB_VEHICLE and COLLISION always, as PX4), the
others are counted by reason (``signing.stats``; ``DecodeCounters.signature_rejected`` in all).
Timestamps and accepted streams persist in ``--signing-state`` (default ``KEY.gcs.state``), so
after a restart the GCS still refuses frames captured before it. A tlog keeps the frames as
received (signed); replay decodes them without the key.
"""

from __future__ import annotations

from pathlib import Path

from mavlink_dialect.signing import LinkSigning, SigningState, default_state_path
from mavlink_dialect.signing_key import load_key

__all__ = ["GCS_LINK_ID", "gcs_signing", "load_key"]

GCS_LINK_ID = 0


def gcs_signing(
    key: bytes, state_path: str | Path | None = None, *, accept_unsigned: bool = False
) -> LinkSigning:
    """The GCS link's signing; with ``state_path`` its state is loaded, written now (SigningError
    if impossible) and kept up to date until ``signing.state.close()``."""
    state = SigningState(state_path)
    state.check_writable()
    return LinkSigning(key, GCS_LINK_ID, state.start_autosave(), accept_unsigned=accept_unsigned, name="gcs")


def default_gcs_state_path(key_path: str | Path) -> Path:
    return default_state_path(key_path, "gcs")
