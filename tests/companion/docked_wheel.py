"""The in-process companion rig, docked, stepped at 250 Hz with the pair as a wheel.

Shared by the safety-stop and bad-input tests: real UDP sockets, vehicle time. ``docked_rig`` is
the fixture (registered as ``rig``); :class:`Wheel` steps it: each Cobot's IMU at 250 Hz, status
at 10 Hz, the GCS's roll setpoint stream at 10 Hz (None: quiet), and the pair as a wheel about
the contact line, J w' = tau + tau_slope - b w, driven by the commanded torque about y_P.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
from test_companion_app import CFG, Rig, _docked_rig, texts

from companion.mainloop import VehicleClock
from companion.settings import CompanionSettings

J_CONTACT = CFG.pair_inertia_kg_m2()[1] + CFG.pair_mass_kg() * CFG.pair.cylinder_radius_m**2
L_M = CFG.pair.cylinder_radius_m
DT_S = 0.004
DAMPING_NM_S = 0.01  # b: the wheel's viscous loss


def docked(settings: CompanionSettings | None = None) -> Iterator[Rig]:
    """The rig with the pair docked (optionally other companion settings), its inboxes empty."""
    r = Rig(VehicleClock()) if settings is None else Rig(VehicleClock(), settings)
    _docked_rig(r)
    for p in (*r.v, r.gcs):
        p.drain()
        p.inbox.clear()
    yield r
    r.close()


@pytest.fixture(name="rig")
def docked_rig() -> Iterator[Rig]:
    yield from docked()


class Wheel:
    """Steps ``rig`` at 250 Hz; keeps what the GCS heard, what was said and how far it rolled."""

    def __init__(self, rig: Rig, slope_torque_Nm: float = 0.0) -> None:
        self.rig = rig
        self.slope_torque_Nm = slope_torque_Nm
        self.k = 0
        self.travelled_m = 0.0
        self.said: list[str] = []
        self.gcs: list[Any] = []

    def step(
        self,
        n: int,
        setpoint: float | None = None,
        imu: tuple[int, ...] = (0, 1),
        links: tuple[int, ...] = (0, 1),
    ) -> None:
        """``n`` ticks: IMU from the Cobots in ``imu``, status from those in ``links``."""
        r = self.rig
        for _ in range(n):
            r.t_us += 4000
            if self.k % 25 == 0:
                for i in links:
                    r.status(i)
                if setpoint is not None:
                    r.gcs.send("shapeshifter_roll_setpoint", 191, 191, 0, 0.0, setpoint, 0.0)
            self.k += 1
            for i in imu:
                r.imu(i)
            r.pump(1)
            for v in r.v:
                v.drain()
            got = r.gcs.drain()
            self.gcs += got
            self.said += texts(got)
            tau = r.motor_torque_y() or 0.0
            r.omega_y += DT_S * (tau + self.slope_torque_Nm - DAMPING_NM_S * r.omega_y) / J_CONTACT
            self.travelled_m += r.omega_y * L_M * DT_S

    def acks(self) -> list[int]:
        return [m.result for m in self.gcs if m.get_type() == "COMMAND_ACK"]
