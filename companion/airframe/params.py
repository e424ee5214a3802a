"""Typed, frozen parameter sets for the Cobot, the docked pair and the world (Titan, Earth).

Raw values come from the TOML files beside this module (see ``loader.py``); derived quantities
(k_t, rotor speed limits, pair inertia, ...) are properties so that an override of a raw value
(``--set cobot.arm_length_m=0.12``) flows into everything computed from it. Derivations are in
``docs/parameters.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class World:
    """An environment: gravity and atmosphere (paper, energy analysis: Titan g, rho)."""

    name: str
    gravity_m_s2: float
    air_density_kg_m3: float
    origin_lat_deg: float
    origin_lon_deg: float
    origin_alt_m: float
    body_radius_m: float


@dataclass(frozen=True, slots=True)
class Battery:
    """A lithium-polymer pack. Energy is capacity times nominal voltage (see ``energy_J``)."""

    cells_in_series: int
    capacity_mAh: float
    nominal_voltage_V: float
    paper_stated_energy_J: float
    cell_full_V: float
    cell_empty_V: float
    internal_resistance_ohm: float

    @property
    def capacity_C(self) -> float:
        """Charge in coulombs: mAh * 3.6."""
        return self.capacity_mAh * 3.6

    @property
    def energy_J(self) -> float:
        """Stored energy E = Q V: 2200 mAh * 11 V = 7.92 kC * 11 V = 24.2 Wh = 87.12 kJ (paper: 870 kJ)."""
        return self.capacity_C * self.nominal_voltage_V


@dataclass(frozen=True, slots=True)
class Efficiency:
    """Chain of efficiencies between battery and air (paper: eta_p, eta_m, eta_c)."""

    propeller: float
    motor: float
    controller: float

    @property
    def total(self) -> float:
        return self.propeller * self.motor * self.controller


@dataclass(frozen=True, slots=True)
class Pem:
    """Permanent electro-magnets of the docking interface (paper: 12 x 10 g, 15 N unpowered)."""

    count: int
    mass_each_kg: float
    holding_force_each_N: float
    capture_distance_m: float
    funnel_tolerance_m: float
    funnel_yaw_tolerance_deg: float

    @property
    def holding_force_total_N(self) -> float:
        return self.count * self.holding_force_each_N


@dataclass(frozen=True, slots=True)
class Cobot:
    """One Cobot (a quadcopter with a hemicylindrical shell). Body frame FRD, PX4 quad-X numbering."""

    mass_kg: float
    rotor_count: int
    propeller_diameter_m: float
    max_thrust_total_N: float
    arm_length_m: float
    thrust_coefficient: float
    torque_to_thrust_m: float
    motor_time_constant_s: float
    min_rotor_speed_rad_s: float
    inertia_flying_kg_m2: tuple[float, float, float]
    height_rotor_to_base_m: float
    drag_coefficient: float
    imu_cobot_index: int
    battery: Battery
    efficiency: Efficiency
    pem: Pem

    @property
    def c_m(self) -> float:
        """Rotor offset along x and y: c = a / sqrt(2) (paper, allocation matrix M)."""
        return self.arm_length_m / math.sqrt(2.0)

    @property
    def max_thrust_rotor_N(self) -> float:
        """Per-rotor thrust limit. Set by the motor's torque limit, so the same on any world."""
        return self.max_thrust_total_N / self.rotor_count

    @property
    def disc_area_m2(self) -> float:
        return math.pi * (0.5 * self.propeller_diameter_m) ** 2

    def k_t(self, world: World) -> float:
        """k_t in f_i = k_t n_i^2 (paper) with n_i in rad/s: C_T rho D^4 / (2 pi)^2."""
        return (
            self.thrust_coefficient
            * world.air_density_kg_m3
            * self.propeller_diameter_m**4
            / (4.0 * math.pi**2)
        )

    def max_rotor_speed_rad_s(self, world: World) -> float:
        """n_max = sqrt(f_max / k_t): the motor's torque limit k_tau f_max is reached there."""
        return math.sqrt(self.max_thrust_rotor_N / self.k_t(world))

    def hover_rotor_speed_rad_s(self, world: World) -> float:
        return math.sqrt(self.mass_kg * world.gravity_m_s2 / self.rotor_count / self.k_t(world))


@dataclass(frozen=True, slots=True)
class Pair:
    """The docked two-Cobot Shapeshifter: a cylinder of radius l and width w rolling about y_B."""

    cylinder_radius_m: float
    cylinder_width_m: float
    height_rotor_to_rotor_m: float
    rolling_resistance: float
    rolling_resistance_min: float
    rolling_resistance_max: float


@dataclass(frozen=True, slots=True)
class Airframe:
    """Everything a simulation, a controller or the energy analysis needs."""

    cobot: Cobot
    pair: Pair
    world: World

    def pair_mass_kg(self) -> float:
        return 2.0 * self.cobot.mass_kg

    def pair_inertia_kg_m2(self) -> tuple[float, float, float]:
        """Inertia of the docked pair in its frame P (paper's B): x, y (cylinder axis), z.

        Each Cobot keeps its own inertia about its CoM; the CoMs sit at +-d from the axis along
        z_P with d = height_rotor_to_rotor / 4 (each Cobot's mass centred between its rotors and
        its base), added by the parallel-axis theorem.
        """
        jx, jy, jz = self.cobot.inertia_flying_kg_m2
        m = self.cobot.mass_kg
        d = self.pair.height_rotor_to_rotor_m / 4.0
        return (2.0 * (jx + m * d * d), 2.0 * (jy + m * d * d), 2.0 * jz)
