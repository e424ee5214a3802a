"""The frames and motor order the companion and the vehicle agree on (the wire contract).

``SHAPESHIFTER_MOTOR_COMMAND`` carries four rotor speeds in PX4's motor order, and ``HIGHRES_IMU``
a Cobot's rates in its own FRD frame; this module says what those indices and frames are, for
every process that packs or reads them (the companion, the SITL's vehicle, the GCS). The rotor
positions that follow from an airframe's arm length are in ``companion/airframe/geometry.py``.
Frames: docs/frames.md.

* Cobot body ``B``: FRD (x forward, y right, z down), as PX4. Rotors in PX4 quad-X order:
  1 front-right CCW, 2 rear-left CCW, 3 front-left CW, 4 rear-right CW. Thrust along -z_B.
  A CCW rotor (seen from above) reacts with +k_tau f about z_B (positive yaw, PX4's KM > 0).
* Pair frame ``P``: the paper's B for the rolling Shapeshifter. y_P is the cylinder (roll) axis,
  z_P the thrust direction of rotors 1-4. The *base* Cobot's FRD frame equals P; the *top*
  Cobot is turned 180 deg about x_P: x_top = x_P, y_top = -y_P, z_top = -z_P.

Paper pairs A..D are the opposite rotors (1,5), (2,6), (3,7), (4,8), at (x, y) = A (+c,-c),
B (+c,+c), C (-c,+c), D (-c,-c) in P. Rotors 1-4 (top Cobot) are its PX4 rotors 1, 3, 2, 4;
rotors 5-8 (base Cobot) its PX4 rotors 3, 1, 4, 2, spinning the other way from PX4's quad-X.
"""

from __future__ import annotations

Vec3 = tuple[float, float, float]

# PX4 quad-X: (x sign, y sign, spin) with spin +1 = CCW (reaction +k_tau f about z_FRD).
PX4_QUAD_X: tuple[tuple[float, float, int], ...] = (
    (+1.0, +1.0, +1),  # 1 front right, CCW
    (-1.0, -1.0, +1),  # 2 rear left, CCW
    (+1.0, -1.0, -1),  # 3 front left, CW
    (-1.0, +1.0, -1),  # 4 rear right, CW
)

# Paper pair index (0..3 = A..D) -> PX4 motor index (0-based) on the top and on the base Cobot.
PAIR_TO_TOP_PX4: tuple[int, int, int, int] = (0, 2, 1, 3)
PAIR_TO_BASE_PX4: tuple[int, int, int, int] = (2, 0, 3, 1)
# Pair A..D: (x sign, y sign) in P, and the yaw reaction of rotors 1-4 (paper M, row 4).
PAIR_XY: tuple[tuple[float, float], ...] = ((+1.0, -1.0), (+1.0, +1.0), (-1.0, +1.0), (-1.0, -1.0))
PAIR_YAW: tuple[float, ...] = (-1.0, +1.0, -1.0, +1.0)


def top_to_pair_rate(omega_top_B: Vec3) -> Vec3:
    """A body rate measured in the top Cobot's FRD frame, expressed in P (180 deg about x)."""
    return (omega_top_B[0], -omega_top_B[1], -omega_top_B[2])


def base_to_pair_rate(omega_base_B: Vec3) -> Vec3:
    """A body rate measured in the base Cobot's FRD frame, expressed in P (identity)."""
    return omega_base_B
