"""Battery read-out: voltage, current and remaining energy from the energy drawn.

Energy stored E = Q V_nominal (``config.Battery.energy_J``: 2200 mAh x 11 V = 87.12 kJ; the paper's
"870 kJ" is ten times that). The physics step integrates the rotors' electrical power (paper's
model, power.py) into ``energy_used_J``; this module only turns that into what a power module
reports. Open-circuit voltage falls linearly per cell from ``cell_full_V`` to ``cell_empty_V`` with
the fraction of energy used; the pack's ``internal_resistance_ohm`` makes the terminal voltage sag
with the current I that delivers the power P: P = (V_oc - I R) I, the smaller root. The I^2 R loss
is not added to the energy drawn (the paper's model counts rotor power only).
"""

from __future__ import annotations

import math

from companion.airframe import Battery
from sitl_models.world_api import BatteryState


def battery_state(battery: Battery, energy_used_J: float, power_W: float) -> BatteryState:
    """What the battery reports after ``energy_used_J`` drawn, while delivering ``power_W``."""
    capacity = battery.energy_J
    remaining = max(capacity - energy_used_J, 0.0)
    fraction = remaining / capacity
    cell = battery.cell_empty_V + (battery.cell_full_V - battery.cell_empty_V) * fraction
    v_oc = battery.cells_in_series * cell
    r = battery.internal_resistance_ohm
    p = max(power_W, 0.0)
    if r <= 0.0:
        current = p / v_oc
    else:
        disc = v_oc * v_oc - 4.0 * r * p
        # beyond the pack's maximum power point the voltage collapses to V_oc / 2
        current = (v_oc - math.sqrt(disc)) / (2.0 * r) if disc > 0.0 else v_oc / (2.0 * r)
    return BatteryState(
        voltage_V=v_oc - current * r,
        current_A=current,
        energy_used_J=energy_used_J,
        energy_remaining_J=remaining,
        remaining_fraction=fraction,
        power_W=p,
    )
