"""STATUSTEXT as text: the string in the message, and MAVLink 2 chunking (``id``/``chunk_seq``)
joined back into one text -- a chunk shorter than the field's 50 characters ends it."""

from __future__ import annotations

from typing import Any

STATUSTEXT_LEN = 50
MAX_OPEN = 64  # texts being joined at once; a sender that never finishes one loses its oldest


def text_of(msg: Any, strip: bool = True) -> str:
    """The text field up to its first NUL, decoded (bad UTF-8 replaced)."""
    text = msg.text
    if isinstance(text, bytes | bytearray):
        text = text.decode("utf-8", "replace")
    text = str(text).split("\x00", 1)[0]
    return text.strip() if strip else text


class TextJoiner:
    """Collects the chunks of each (sysid, id); ``add`` returns the whole text once it is complete
    (at once for an unchunked STATUSTEXT, id 0), else None."""

    def __init__(self) -> None:
        self._chunks: dict[tuple[int, int], dict[int, str]] = {}

    def add(self, sysid: int, msg: Any) -> str | None:
        part = text_of(msg, strip=False)
        if msg.id:
            key = (sysid, int(msg.id))
            chunks = self._chunks.setdefault(key, {})
            chunks[int(msg.chunk_seq)] = part
            if len(part) >= STATUSTEXT_LEN:
                if len(self._chunks) > MAX_OPEN:
                    self._chunks.pop(next(iter(self._chunks)))
                return None
            part = "".join(chunks[k] for k in sorted(chunks))
            del self._chunks[key]
        return part.strip()
