"""The MAVLink parameter protocol: PARAM_REQUEST_LIST, PARAM_REQUEST_READ, PARAM_SET -> PARAM_VALUE.

As PX4: the whole list on request, one PARAM_VALUE per read and per set (the new value, or the
unchanged one when the set is refused, with PARAM_ERROR and a STATUSTEXT giving the reason), INT32
values bytewise. A read of an unknown name or index gets PARAM_ERROR (PX4 stays silent; the
newer protocol allows the error message) and is counted.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle.params import ParamError, decode_bytewise

if TYPE_CHECKING:
    from sitl_models.vehicle.vehicle import Vehicle

    from .link import UdpMavLink


def _name(raw: Any) -> str:
    if isinstance(raw, bytes):
        raw = raw.decode("ascii", errors="replace")
    return str(raw).split("\x00", 1)[0]


def param_value(v: Vehicle, name: str) -> Any:
    store = v.params
    spec = store.spec(name)
    return mavlink.MAVLink_param_value_message(
        name.encode("ascii"), store.wire_value(name), spec.param_type, len(store), store.index(name)
    )


def _error(v: Vehicle, link: UdpMavLink, src: Any, name: str, index: int, error: int) -> None:
    link.send(
        mavlink.MAVLink_param_error_message(
            src.get_srcSystem(),
            src.get_srcComponent(),
            name.encode("ascii", errors="replace")[:16],
            index,
            error,
        )
    )


def handle(v: Vehicle, link: UdpMavLink, msg: Any) -> None:
    t = msg.get_type()
    store = v.params
    if t == "PARAM_REQUEST_LIST":
        v.counters["param_list"] += 1
        for name in store.names:
            link.send(param_value(v, name))
        return
    if t == "PARAM_REQUEST_READ":
        idx = int(msg.param_index)
        found = store.name_at(idx) if idx >= 0 else _name(msg.param_id)
        if found is None or found not in store:
            v.counters["param_unknown"] += 1
            _error(v, link, msg, _name(msg.param_id), idx, mavlink.MAV_PARAM_ERROR_DOES_NOT_EXIST)
            return
        link.send(param_value(v, found))
        return
    # PARAM_SET
    name = _name(msg.param_id)
    if name not in store:
        v.counters["param_unknown"] += 1
        _error(v, link, msg, name, -1, mavlink.MAV_PARAM_ERROR_DOES_NOT_EXIST)
        v.statustext(mavlink.MAV_SEVERITY_WARNING, f"Parameter {name} unknown")
        return
    spec = store.spec(name)
    ptype = int(msg.param_type)
    if ptype != spec.param_type:
        v.counters["param_refused"] += 1
        _error(v, link, msg, name, store.index(name), mavlink.MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE)
        v.statustext(mavlink.MAV_SEVERITY_WARNING, f"Parameter {name}: type {ptype} != {spec.param_type}")
        link.send(param_value(v, name))
        return
    value = decode_bytewise(float(msg.param_value), ptype)
    try:
        store.set(name, value)
        v.counters["param_set"] += 1
        if spec.reboot_required:
            v.statustext(mavlink.MAV_SEVERITY_INFO, f"{name} takes effect after a restart")
    except ParamError as exc:
        v.counters["param_refused"] += 1
        err = (
            mavlink.MAV_PARAM_ERROR_READ_ONLY if spec.readonly else mavlink.MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE
        )
        _error(v, link, msg, name, store.index(name), err)
        v.statustext(mavlink.MAV_SEVERITY_WARNING, f"Parameter refused: {exc}")
    link.send(param_value(v, name))
