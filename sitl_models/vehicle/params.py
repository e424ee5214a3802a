"""The vehicle's parameters, with PX4's names, types and the MAVLink parameter encoding.

PX4 sends INT32 parameters *bytewise* in PARAM_VALUE.param_value (the four bytes of the int32
reinterpreted as a float, MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE, as QGroundControl and
MAVSDK expect from PX4); REAL32 ones as plain floats. Values are validated on PARAM_SET (type,
finiteness, range); a refused set keeps the old value, which PARAM_VALUE then reports.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Iterable
from dataclasses import dataclass

from mavlink_dialect.generated import shapeshifter as mavlink

REAL32 = mavlink.MAV_PARAM_TYPE_REAL32
INT32 = mavlink.MAV_PARAM_TYPE_INT32


@dataclass(frozen=True, slots=True)
class ParamSpec:
    name: str
    param_type: int  # REAL32 or INT32
    default: float
    minimum: float
    maximum: float
    description: str
    readonly: bool = False
    reboot_required: bool = False


def f(name: str, default: float, lo: float, hi: float, desc: str, **kw: bool) -> ParamSpec:
    return ParamSpec(name, REAL32, default, lo, hi, desc, **kw)


def i(name: str, default: int, lo: int, hi: int, desc: str, **kw: bool) -> ParamSpec:
    return ParamSpec(name, INT32, float(default), float(lo), float(hi), desc, **kw)


def encode_bytewise(value: float, param_type: int) -> float:
    """The float that carries ``value`` in PARAM_VALUE (bytewise for INT32, as PX4)."""
    if param_type == INT32:
        return float(struct.unpack("<f", struct.pack("<i", int(value)))[0])
    return float(value)


def decode_bytewise(wire: float, param_type: int) -> float:
    """Inverse of ``encode_bytewise`` for a PARAM_SET value."""
    if param_type == INT32:
        return float(struct.unpack("<i", struct.pack("<f", wire))[0])
    return float(wire)


class ParamError(ValueError):
    """A PARAM_SET that cannot be applied; the message says why."""


class ParamStore:
    """Named values with fixed order (PARAM_VALUE.param_index) and a change counter."""

    def __init__(self, specs: Iterable[ParamSpec]) -> None:
        self._specs: dict[str, ParamSpec] = {}
        for s in specs:
            if len(s.name) > 16:
                raise ValueError(f"parameter name {s.name!r} is longer than 16 characters")
            if s.name in self._specs:
                raise ValueError(f"duplicate parameter {s.name}")
            self._specs[s.name] = s
        self._names = list(self._specs)
        self._values = {n: s.default for n, s in self._specs.items()}
        self.version = 0  # +1 on every successful change

    def __contains__(self, name: str) -> bool:
        return name in self._specs

    def __len__(self) -> int:
        return len(self._names)

    @property
    def names(self) -> list[str]:
        return list(self._names)

    def spec(self, name: str) -> ParamSpec:
        return self._specs[name]

    def index(self, name: str) -> int:
        return self._names.index(name)

    def name_at(self, index: int) -> str | None:
        return self._names[index] if 0 <= index < len(self._names) else None

    def get(self, name: str) -> float:
        return self._values[name]

    def get_int(self, name: str) -> int:
        return int(self._values[name])

    def set(self, name: str, value: float, *, force: bool = False) -> float:
        """Set ``name``; raises ParamError (old value kept) if the value is not acceptable."""
        spec = self._specs.get(name)
        if spec is None:
            raise ParamError(f"unknown parameter {name!r}")
        if spec.readonly and not force:
            raise ParamError(f"{name} is read-only")
        if not math.isfinite(value):
            raise ParamError(f"{name}: {value} is not a finite number")
        if spec.param_type == INT32:
            if value != int(value):
                raise ParamError(f"{name} is an integer, got {value}")
            value = float(int(value))
        if not spec.minimum <= value <= spec.maximum:
            raise ParamError(f"{name}={value:g} outside [{spec.minimum:g}, {spec.maximum:g}]")
        if self._values[name] != value:
            self._values[name] = value
            self.version += 1
        return value

    def wire_value(self, name: str) -> float:
        return encode_bytewise(self._values[name], self._specs[name].param_type)
