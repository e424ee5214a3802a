"""The dialect's shared test vectors (``dialect_vectors.json``) and how Python packs and compares them.

The JSON file is the single source of the values; the C test (``tests/dialect/test_dialect_c.py``) and the
MAVSDK test (``tests/dialect/test_dialect_mavsdk.py``) read them through this module.
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mavlink_dialect import loader

VECTORS_JSON = Path(__file__).resolve().with_name("dialect_vectors.json")
_SPECIAL_FLOATS = {"NaN": math.nan, "Infinity": math.inf, "-Infinity": -math.inf}


@dataclass(frozen=True)
class Vector:
    """One message with fixed header (sysid, compid, seq) and field values (resolved)."""

    id: str
    sysid: int
    compid: int
    seq: int
    message: str
    fields: dict[str, Any]

    @property
    def message_class(self) -> Any:
        """The generated pymavlink class, e.g. ``MAVLink_shapeshifter_dock_status_message``."""
        return loader.mavlink.mavlink_map[getattr(loader.mavlink, f"MAVLINK_MSG_ID_{self.message}")]


def _resolve(name: str, value: Any) -> Any:
    if isinstance(value, list):
        return [_resolve(name, v) for v in value]
    if isinstance(value, str):
        if value in _SPECIAL_FLOATS:
            return _SPECIAL_FLOATS[value]
        if name == "command":
            return int(getattr(loader.mavlink, value))
        raise ValueError(f"field {name}: unknown symbolic value {value!r}")
    return value


def load_vectors() -> list[Vector]:
    doc = json.loads(VECTORS_JSON.read_text(encoding="utf-8"))
    out = []
    for raw in doc["vectors"]:
        fields = {k: _resolve(k, v) for k, v in raw["fields"].items()}
        out.append(Vector(raw["id"], raw["sysid"], raw["compid"], raw["seq"], raw["message"], fields))
    return out


def pack_pymavlink(v: Vector) -> bytes:
    """The MAVLink 2 frame pymavlink packs for ``v`` (its own sysid, compid and seq)."""
    mav = loader.new_codec(v.sysid, v.compid)
    mav.seq = v.seq
    encode = getattr(mav, f"{v.message.lower()}_encode")
    return bytes(encode(**v.fields).pack(mav))


def f32(x: float) -> float:
    """``x`` rounded to the nearest float32, as the wire carries it."""
    return float(struct.unpack("<f", struct.pack("<f", x))[0])


def same_value(a: Any, b: Any) -> bool:
    """Equal as the wire sees it: NaN equals NaN, -0.0 differs from 0.0, lists element-wise."""
    if isinstance(a, (list, tuple)) or isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same_value(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) or isinstance(b, float):
        fa, fb = float(a), float(b)
        if math.isnan(fa) or math.isnan(fb):
            return math.isnan(fa) and math.isnan(fb)
        return fa == fb and math.copysign(1.0, fa) == math.copysign(1.0, fb)
    return bool(a == b)


def field_mismatches(expected: dict[str, Any], got: dict[str, Any]) -> list[str]:
    """Names and values of the fields in ``expected`` that ``got`` does not match."""
    return [
        f"{name}: expected {want!r}, got {got.get(name)!r}"
        for name, want in expected.items()
        if name not in got or not same_value(want, got[name])
    ]
