"""Load ``Airframe`` from the TOML files shipped with the package, with ``--set`` overrides.

Overrides are dotted paths into the merged TOML document, e.g. ``cobot.arm_length_m=0.12``,
``cobot.battery.capacity_mAh=3000`` or ``world.air_density_kg_m3=5.3``. A path that does not exist,
a value of the wrong type or a number that is not finite (TOML reads ``inf`` and ``nan``) is an
error naming the path, never silently ignored.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from collections.abc import Iterable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any, TypeVar, get_type_hints

from .params import Airframe, Battery, Cobot, Efficiency, Pair, Pem, World

WORLDS = ("titan", "earth")

T = TypeVar("T")


class ConfigError(ValueError):
    """A configuration file or override that cannot be applied; the message names the key."""


def _read_toml(name: str) -> dict[str, Any]:
    text = resources.files(__package__).joinpath(name).read_text(encoding="utf-8")
    return tomllib.loads(text)


def _parse_value(raw: str) -> Any:
    """Parse an override value as TOML (numbers, booleans, arrays, quoted strings) or a bare string."""
    try:
        return tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        return raw


def apply_override(doc: dict[str, Any], assignment: str) -> None:
    """Apply one ``dotted.key=value`` assignment to ``doc`` in place."""
    if "=" not in assignment:
        raise ConfigError(f"override {assignment!r}: expected KEY=VALUE, e.g. cobot.mass_kg=0.9")
    key, raw = assignment.split("=", 1)
    parts = key.strip().split(".")
    node: Any = doc
    for i, part in enumerate(parts[:-1]):
        if not isinstance(node, dict) or part not in node:
            raise ConfigError(f"override {key!r}: no section {'.'.join(parts[: i + 1])!r}")
        node = node[part]
    leaf = parts[-1]
    if not isinstance(node, dict) or leaf not in node:
        known = ", ".join(sorted(node)) if isinstance(node, dict) else ""
        raise ConfigError(f"override {key!r}: unknown parameter (known here: {known})")
    old = node[leaf]
    new = _parse_value(raw.strip())
    if isinstance(old, dict):
        raise ConfigError(f"override {key!r}: is a section, not a parameter")
    if isinstance(old, bool) != isinstance(new, bool):
        raise ConfigError(f"override {key!r}: expected {type(old).__name__}, got {raw!r}")
    if isinstance(old, float) and isinstance(new, int):
        new = float(new)
    if isinstance(old, list) and isinstance(new, list):
        new = [float(x) if isinstance(x, int) else x for x in new]
    if type(new) is not type(old):
        raise ConfigError(f"override {key!r}: expected {type(old).__name__}, got {raw!r}")
    node[leaf] = new


def _build(cls: type[T], table: Mapping[str, Any], where: str) -> T:
    hints = get_type_hints(cls)
    fields = {f.name for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    missing = fields - set(table)
    extra = set(table) - fields
    if missing:
        raise ConfigError(f"[{where}] is missing {sorted(missing)}")
    if extra:
        raise ConfigError(f"[{where}] has unknown keys {sorted(extra)}")
    kwargs: dict[str, Any] = {}
    for name in fields:
        value = table[name]
        hint = hints[name]
        if hint is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if isinstance(value, list):
            value = tuple(float(v) for v in value)
        kwargs[name] = value
    return cls(**kwargs)


def load_document(world: str = "titan", overrides: Iterable[str] = ()) -> dict[str, Any]:
    """The merged TOML document (cobot + pair + world) after overrides."""
    if world not in WORLDS:
        raise ConfigError(f"unknown world {world!r}; choose one of {', '.join(WORLDS)}")
    doc = _read_toml("cobot.toml")
    doc.update(_read_toml(f"{world}.toml"))
    for assignment in overrides:
        apply_override(doc, assignment)
    _check_finite(doc, "")
    return doc


def _check_finite(node: Any, where: str) -> None:
    """Every number in the document is finite: TOML (and so ``--set``) also reads inf and nan."""
    if isinstance(node, dict):
        for key, value in node.items():
            _check_finite(value, f"{where}.{key}" if where else key)
    elif isinstance(node, list):
        for value in node:
            _check_finite(value, where)
    elif isinstance(node, float) and not math.isfinite(node):
        raise ConfigError(f"{where} must be a finite number, got {node}")


def from_document(doc: Mapping[str, Any]) -> Airframe:
    c = dict(doc["cobot"])
    battery = _build(Battery, c.pop("battery"), "cobot.battery")
    efficiency = _build(Efficiency, c.pop("efficiency"), "cobot.efficiency")
    pem = _build(Pem, c.pop("pem"), "cobot.pem")
    c.update(battery=battery, efficiency=efficiency, pem=pem)
    hints = get_type_hints(Cobot)
    for k, v in list(c.items()):
        if hints.get(k) is float and isinstance(v, int) and not isinstance(v, bool):
            c[k] = float(v)
        if isinstance(v, list):
            c[k] = tuple(float(x) for x in v)
    fields = {f.name for f in dataclasses.fields(Cobot)}
    if set(c) != fields:
        raise ConfigError(f"[cobot] keys differ from the model: {sorted(set(c) ^ fields)}")
    cobot = Cobot(**c)
    pair = _build(Pair, doc["pair"], "pair")
    world = _build(World, doc["world"], "world")
    cfg = Airframe(cobot=cobot, pair=pair, world=world)
    validate(cfg)
    return cfg


def validate(cfg: Airframe) -> None:
    """Reject physically meaningless values with the parameter's name."""
    checks = {
        "cobot.mass_kg": cfg.cobot.mass_kg,
        "cobot.arm_length_m": cfg.cobot.arm_length_m,
        "cobot.max_thrust_total_N": cfg.cobot.max_thrust_total_N,
        "cobot.thrust_coefficient": cfg.cobot.thrust_coefficient,
        "cobot.propeller_diameter_m": cfg.cobot.propeller_diameter_m,
        "cobot.battery.capacity_mAh": cfg.cobot.battery.capacity_mAh,
        "world.air_density_kg_m3": cfg.world.air_density_kg_m3,
        "world.gravity_m_s2": cfg.world.gravity_m_s2,
        "pair.cylinder_radius_m": cfg.pair.cylinder_radius_m,
    }
    for name, value in checks.items():
        if not value > 0.0:
            raise ConfigError(f"{name} must be > 0, got {value}")
    if cfg.cobot.rotor_count != 4:
        raise ConfigError("cobot.rotor_count must be 4 (quad-X)")
    if not 0.0 <= cfg.pair.rolling_resistance <= 1.0:
        raise ConfigError("pair.rolling_resistance must be in [0, 1]")


def load_airframe(world: str = "titan", overrides: Iterable[str] = ()) -> Airframe:
    """Load the shipped parameters for ``world`` and apply ``--set`` style overrides."""
    return from_document(load_document(world, overrides))


def dump_effective(world: str = "titan", overrides: Iterable[str] = ()) -> str:
    """The effective configuration as JSON, with derived values, for ``--print-config``."""
    doc = load_document(world, overrides)
    cfg = from_document(doc)
    derived = {
        "k_t_N_per_rad2_s2": cfg.cobot.k_t(cfg.world),
        "max_rotor_speed_rad_s": cfg.cobot.max_rotor_speed_rad_s(cfg.world),
        "hover_rotor_speed_rad_s": cfg.cobot.hover_rotor_speed_rad_s(cfg.world),
        "battery_energy_J": cfg.cobot.battery.energy_J,
        "pair_inertia_kg_m2": cfg.pair_inertia_kg_m2(),
        "c_m": cfg.cobot.c_m,
    }
    return json.dumps({"parameters": doc, "derived": derived}, indent=2)


def config_dir() -> Path:
    return Path(str(resources.files(__package__)))
