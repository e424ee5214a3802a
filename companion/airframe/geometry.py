"""Rotor geometry of one Cobot and of the docked pair, from the airframe's arm length.

The motor order and the frames themselves are the wire contract, ``mavlink_dialect.pair_frames``;
this module places the rotors of an airframe in them, for the SITL's physics and mixer and the
GCS's view.

Frames (see docs/frames.md):

* World: NED (x north, y east, z down), as PX4.
* Cobot body ``B``: FRD (x forward, y right, z down), as PX4. Rotors in PX4 quad-X order:
  1 front-right CCW, 2 rear-left CCW, 3 front-left CW, 4 rear-right CW. Thrust along -z_B.
  A CCW rotor (seen from above) reacts with +k_tau f about z_B (positive yaw, PX4's KM > 0).
* Pair frame ``P``: the paper's B for the rolling Shapeshifter (Fig. 5, eq. for M). Its origin is
  on the cylinder axis, y_P is the cylinder (roll) axis, and z_P is the thrust direction of
  rotors 1-4 (paper: f_cmd = sum f_1..4 - sum f_5..8). The *base* Cobot (the one that lands and
  is docked onto, lying on its shell with propellers pointing to the ground) has its FRD frame
  equal to P. The *top* Cobot (the one that flies onto it) is turned 180 deg about x_P:
  x_top = x_P, y_top = -y_P, z_top = -z_P. At rest in dock pose z_P points up (the base's FRD z
  is flipped), so the top Cobot and its rotors 1-4 are on the +z_P side (z = +h/2) and the base's
  rotors 5-8 on the -z_P side (z = -h/2): each Cobot's rotors lie on its own far side of the
  docking plane, as in ``sitl_models/physics/docking.py`` (top CoM at +face, base CoM at -face).

Paper pairs A..D are the opposite rotors (1,5), (2,6), (3,7), (4,8). With M's rows
tau_x = c(-fA + fB + fC - fD), tau_y = c(-fA - fB + fC + fD), tau_z = k_tau(-fA + fB - fC + fD)
and f along +z_P at (x, y), tau = (y f, -x f, .) so A=(+c,-c), B=(+c,+c), C=(-c,+c), D=(-c,-c).
Rotors 1-4 (top Cobot) in its own FRD frame are then PX4 rotors 1, 3, 2, 4 (same spins as PX4).
Rotors 5-8 (base Cobot) sit at the same (x, y) with thrust along -z_P and react +k_tau f_i about
z_P for pair A and C: the base Cobot spins its propellers the other way from PX4's quad-X, as
the paper says ("identical, with the exception of ... the spin direction of the propellers").
"""

from __future__ import annotations

from dataclasses import dataclass

from mavlink_dialect.pair_frames import PAIR_XY, PAIR_YAW, PX4_QUAD_X

from .params import Cobot

Vec3 = tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class Rotor:
    """One rotor: position and thrust axis in the frame it is given in, and its yaw reaction.

    The rotor's force is ``f_i * thrust_axis`` and its reaction torque ``yaw_sign * k_tau * f_i``
    about ``thrust_axis``'s frame z axis (sign included in ``reaction_axis``).
    """

    position_m: Vec3
    thrust_axis: Vec3
    reaction_axis: Vec3


def cobot_rotors_B(cobot: Cobot, reversed_spin: bool = False) -> tuple[Rotor, ...]:
    """The four rotors of a Cobot in its FRD body frame, PX4 quad-X order.

    ``reversed_spin`` is the base Cobot's propeller set (every spin the other way).
    """
    c = cobot.c_m
    rotors = []
    for sx, sy, spin in PX4_QUAD_X:
        s = -spin if reversed_spin else spin
        rotors.append(Rotor((sx * c, sy * c, 0.0), (0.0, 0.0, -1.0), (0.0, 0.0, float(s))))
    return tuple(rotors)


def pair_rotors_P(cobot: Cobot, height_rotor_to_rotor_m: float) -> tuple[Rotor, ...]:
    """The eight rotors 1..8 of the docked pair in frame P (paper's numbering).

    Rotors 1-4 thrust along +z_P and sit at z = +h/2 (the top Cobot's side); rotors 5-8 thrust
    along -z_P at z = -h/2 (the base's side). The torques do not depend on z (every thrust is
    along z_P); the positions set each rotor's airspeed while rolling (v + omega x r).

    Reaction torques follow the paper's M: rotor i in 1-4 reacts ``PAIR_YAW[i]`` k_tau f_i about
    z_P, rotor i+4 reacts ``-PAIR_YAW[i]`` k_tau f_(i+4), so the pair X reacts
    ``PAIR_YAW[i]`` k_tau (f_i - f_(i+4)) = ``PAIR_YAW[i]`` k_tau f_X. Seen from +z_P, rotors
    i and i+4 spin opposite ways (paper: "(1, 5) have opposite directions of rotation").
    """
    c = cobot.c_m
    h2 = 0.5 * height_rotor_to_rotor_m
    top = [
        Rotor((sx * c, sy * c, +h2), (0.0, 0.0, 1.0), (0.0, 0.0, yaw))
        for (sx, sy), yaw in zip(PAIR_XY, PAIR_YAW, strict=True)
    ]
    base = [
        Rotor((sx * c, sy * c, -h2), (0.0, 0.0, -1.0), (0.0, 0.0, -yaw))
        for (sx, sy), yaw in zip(PAIR_XY, PAIR_YAW, strict=True)
    ]
    return tuple(top + base)
