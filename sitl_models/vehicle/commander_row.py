"""The commander's continuous state, kept in its Cobot's flight-core row (``fc.layout`` C_* columns).

The Python ``Commander`` reads and writes these attributes as plain values (``armed``, ``mode``,
``land``, ``takeoff_state``, ``_auto`` ...); the descriptors here store them in the row, where the
compiled tick (``fc.jit_commander``) reads and writes the same columns. So there is one state, two
ways to advance it per tick, and no copying between them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sitl_models.vehicle.fc import layout as L  # noqa: N812
from sitl_models.vehicle.fc.auto_reference import Reference
from sitl_models.vehicle.fc.land_detector import LandState
from sitl_models.vehicle.fc.quat import Vec3
from sitl_models.vehicle.fc.rows import (
    Column,
    HasRow,
    decode_setpoint,
    encode_setpoint,
    read_constraints,
    write_constraints,
)
from sitl_models.vehicle.fc.takeoff import TakeoffPhase, TakeoffState

from .px4_modes import FlightMode

Arr = NDArray[np.float64]
MODES: tuple[FlightMode, ...] = tuple(FlightMode)
_MODE_CODES = {m: i for i, m in enumerate(MODES)}
_ORDER = (FlightMode.HOLD, FlightMode.TAKEOFF, FlightMode.LAND, FlightMode.RTL, FlightMode.OFFBOARD)
if [_MODE_CODES[m] for m in _ORDER] != [
    L.MODE_HOLD,
    L.MODE_TAKEOFF,
    L.MODE_LAND,
    L.MODE_RTL,
    L.MODE_OFFBOARD,
]:
    raise ImportError("fc.layout MODE_* do not follow px4_modes.FlightMode")
RTL_PHASES = ("", "climb", "return", "land")  # fc.layout RTL_NONE .. RTL_LAND


def _write_mode(r: Arr, m: FlightMode) -> None:
    r[L.C_MODE] = _MODE_CODES[m]


def _write_land(r: Arr, s: LandState) -> None:
    r[L.C_LANDED], r[L.C_LAND_SINCE] = (1.0 if s.landed else 0.0), s.since_s


def _write_takeoff(r: Arr, s: TakeoffState) -> None:
    r[L.C_TKO_PHASE], r[L.C_TKO_ARMED_T], r[L.C_TKO_PROGRESS] = int(s.phase), s.armed_t_s, s.ramp_progress


def _write_offboard(r: Arr, sp: Any) -> None:
    kind, vals = encode_setpoint(sp)
    r[L.C_OFB_KIND] = kind
    r[L.C_OFB : L.C_OFB + L.NSP] = vals


mode = Column(lambda r: MODES[int(r[L.C_MODE])], _write_mode)
land = Column(lambda r: LandState(bool(r[L.C_LANDED] != 0.0), float(r[L.C_LAND_SINCE])), _write_land)
takeoff_state = Column(
    lambda r: TakeoffState(
        TakeoffPhase(int(r[L.C_TKO_PHASE])), float(r[L.C_TKO_ARMED_T]), float(r[L.C_TKO_PROGRESS])
    ),
    _write_takeoff,
)
constraints = Column(read_constraints, write_constraints)
offboard_sp: Column[Any] = Column(
    lambda r: decode_setpoint(r[L.C_OFB_KIND], r[L.C_OFB : L.C_OFB + L.NSP]), _write_offboard
)


def _v3(r: Arr, col: int) -> Vec3:
    return (float(r[col]), float(r[col + 1]), float(r[col + 2]))


@dataclass(slots=True)
class Auto:
    """An auto mode's target and reference (what ``Commander._enter`` sets up)."""

    target: Vec3
    ref: Reference
    rtl_phase: str = ""  # "climb", "return", "land" in Return


class AutoView:
    """``Auto`` read from and written to the row in place (``commander._auto.ref = ...``)."""

    __slots__ = ("row",)

    def __init__(self, row: Arr) -> None:
        self.row = row

    @property
    def target(self) -> Vec3:
        return _v3(self.row, L.C_TARGET)

    @target.setter
    def target(self, v: Vec3) -> None:
        self.row[L.C_TARGET : L.C_TARGET + 3] = v

    @property
    def ref(self) -> Reference:
        r = self.row
        return Reference(_v3(r, L.C_REF_P), _v3(r, L.C_REF_V), _v3(r, L.C_REF_A))

    @ref.setter
    def ref(self, ref: Reference) -> None:
        r = self.row
        r[L.C_REF_P : L.C_REF_P + 3] = ref.p_ned_m
        r[L.C_REF_V : L.C_REF_V + 3] = ref.v_ned_m_s
        r[L.C_REF_A : L.C_REF_A + 3] = ref.a_ned_m_s2

    @property
    def rtl_phase(self) -> str:
        return RTL_PHASES[int(self.row[L.C_RTL_PHASE])]

    @rtl_phase.setter
    def rtl_phase(self, phase: str) -> None:
        self.row[L.C_RTL_PHASE] = RTL_PHASES.index(phase)


def _read_auto(r: Arr) -> AutoView | None:
    return AutoView(r) if r[L.C_AUTO] != 0.0 else None


def _write_auto(r: Arr, a: Auto | AutoView | None) -> None:
    if a is None:
        r[L.C_AUTO] = 0.0
        return
    view = AutoView(r)
    view.target, view.ref, view.rtl_phase = a.target, a.ref, a.rtl_phase
    r[L.C_AUTO] = 1.0


class _AutoColumn:
    """``Commander._auto``: set from an ``Auto`` (or None), read back as an ``AutoView`` of the row."""

    def __get__(self, obj: HasRow, owner: Any = None) -> AutoView | None:
        return _read_auto(obj.row)

    def __set__(self, obj: HasRow, value: Auto | AutoView | None) -> None:
        _write_auto(obj.row, value)


auto = _AutoColumn()
