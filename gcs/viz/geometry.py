"""Shapes the 3D view draws, from the configuration (pure numpy, no rerun calls).

Body frame FRD with its origin at the Cobot's centre of mass (the pose the vehicle reports), as
the SITL's docking model (``physics/pack.py``, ``physics/docking.py``): the flat docking face with
its PEMs lies d = h_rotor_to_rotor / 4 below the CoM (z_B = +d) and the rotors d above it (z_B = -d,
each Cobot's rotors on its own far side of the docking plane, ``companion/airframe/geometry.py``).
The shell is the half cylinder of radius l (``pair.cylinder_radius_m``) and width w whose axis runs
along y_B in the face, on the -z_B side (a dome over the rotors in flight). Docked, the two half
shells close into the cylinder around the axis; frame P is the base Cobot's FRD frame, its origin the axis.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from companion.airframe import Airframe
from companion.airframe.geometry import cobot_rotors_B

F64 = NDArray[np.float64]


def shell_mesh_B(cfg: Airframe, segments: int = 16) -> tuple[F64, NDArray[np.uint32]]:
    """Vertices (N, 3) and triangles (M, 3) of one Cobot's half shell and docking face."""
    radius = cfg.pair.cylinder_radius_m
    half_w = 0.5 * cfg.pair.cylinder_width_m
    h = face_offset_B_m(cfg)
    theta = np.linspace(0.0, math.pi, segments + 1)
    x = radius * np.cos(theta)
    z = h - radius * np.sin(theta)
    left = np.stack([x, np.full_like(x, -half_w), z], axis=1)
    right = np.stack([x, np.full_like(x, half_w), z], axis=1)
    vertices = np.concatenate([left, right])
    n = segments + 1
    tris: list[tuple[int, int, int]] = []
    for i in range(segments):
        tris.append((i, i + 1, n + i))
        tris.append((i + 1, n + i + 1, n + i))
    # End caps (half discs) as fans around the axis points.
    centre_left = len(vertices)
    centre_right = centre_left + 1
    vertices = np.concatenate([vertices, [[0.0, -half_w, h], [0.0, half_w, h]]])
    for i in range(segments):
        tris.append((centre_left, i + 1, i))
        tris.append((centre_right, n + i, n + i + 1))
    return vertices.astype(np.float64), np.asarray(tris, dtype=np.uint32)


def face_offset_B_m(cfg: Airframe) -> float:
    """z_B of the docking face below the CoM (and of the rotors above it, negated)."""
    return 0.25 * cfg.pair.height_rotor_to_rotor_m


def rotor_origins_B(cfg: Airframe) -> F64:
    """(4, 3) rotor centres in FRD about the CoM, PX4 motor order."""
    xy = np.asarray([r.position_m for r in cobot_rotors_B(cfg.cobot)], dtype=np.float64)
    xy[:, 2] = -face_offset_B_m(cfg)
    return xy


def thrust_vectors_B(cfg: Airframe, rotor_speed_rad_s: F64, length_at_max_m: float = 0.25) -> F64:
    """(..., 4, 3) thrust arrows: along -z_B, length proportional to f = k_t n^2 (full length at
    the motor's maximum thrust). NaN speeds draw no arrow (zero length)."""
    k_t = cfg.cobot.k_t(cfg.world)
    f_max = cfg.cobot.max_thrust_rotor_N
    n = np.nan_to_num(np.asarray(rotor_speed_rad_s, dtype=np.float64), nan=0.0)
    f = k_t * n * n
    out = np.zeros((*n.shape, 3))
    out[..., 2] = -length_at_max_m * np.clip(f / f_max, 0.0, 1.5)
    return out


def pem_boxes_B(cfg: Airframe) -> tuple[F64, F64]:
    """Centres (2, 3) and half sizes (2, 3) of the two docking sides' PEM plates."""
    h = face_offset_B_m(cfg)
    q = 0.25 * cfg.pair.cylinder_width_m
    side = 0.3 * cfg.pair.cylinder_radius_m
    centres = np.array([[0.0, -q, h], [0.0, q, h]])
    half = np.array([[side, 0.4 * q, 0.006]] * 2)
    return centres, half


def pair_axis_offset_B(cfg: Airframe) -> F64:
    """Where the pair's cylinder axis sits in the base Cobot's FRD frame (its docking face)."""
    return np.array([0.0, 0.0, face_offset_B_m(cfg)])


HeightFn = Callable[[float, float], float]


def flat_terrain(_north_m: float, _east_m: float) -> float:
    return 0.0


def terrain_mesh_ned(
    height_m: HeightFn,
    centre_ne_m: tuple[float, float] = (0.0, 0.0),
    half_extent_m: float = 60.0,
    n: int = 41,
) -> tuple[F64, NDArray[np.uint32], NDArray[np.uint8]]:
    """A square grid of the terrain in world NED (z = -height): vertices, triangles, colours."""
    north = np.linspace(centre_ne_m[0] - half_extent_m, centre_ne_m[0] + half_extent_m, n)
    east = np.linspace(centre_ne_m[1] - half_extent_m, centre_ne_m[1] + half_extent_m, n)
    nn, ee = np.meshgrid(north, east, indexing="ij")
    up = np.array(
        [
            [height_m(float(a), float(b)) for a, b in zip(ra, rb, strict=True)]
            for ra, rb in zip(nn, ee, strict=True)
        ]
    )
    vertices = np.stack([nn.ravel(), ee.ravel(), -up.ravel()], axis=1)
    idx = np.arange(n * n).reshape(n, n)
    a = idx[:-1, :-1].ravel()
    b = idx[1:, :-1].ravel()
    c = idx[:-1, 1:].ravel()
    d = idx[1:, 1:].ravel()
    tris = np.concatenate([np.stack([a, b, c], 1), np.stack([b, d, c], 1)]).astype(np.uint32)
    return (
        vertices,
        tris,
        terrain_colours(up, float(north[1] - north[0]), float(east[1] - east[0])).reshape(-1, 3),
    )


def terrain_colours(
    up_m: F64, d_north_m: float, d_east_m: float, z_factor: float = 5.0
) -> NDArray[np.uint8]:
    """Relief colours of a height grid (north, east; at least 2 x 2) -> (north, east, 3) RGB: a
    hypsometric tint (Titan's tholin orange, dark in the lows, sand in the highs) times a
    hillshade (Lambert, sun from the north-west 45 deg up, as on a topographic map; heights
    exaggerated ``z_factor`` times, so the demo's gentle flank shows), so slopes and ridges show
    from above."""
    span = float(up_m.max() - up_m.min())
    height = (up_m - up_m.min()) / span if span > 1e-9 else np.full(up_m.shape, 0.5)
    low, high = np.array([120.0, 78.0, 40.0]), np.array([200.0, 150.0, 90.0])
    tint = low + (high - low) * height[..., None]
    d_up_dn, d_up_de = np.gradient(up_m * z_factor, d_north_m, d_east_m)
    # Surface normal in (north, east, up) and the sun's direction (from the north-west, 45 deg up).
    normal = np.stack([-d_up_dn, -d_up_de, np.ones_like(up_m)], axis=-1)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    sun = np.array([math.sqrt(0.25), -math.sqrt(0.25), math.sqrt(0.5)])
    lit = np.clip(normal @ sun, 0.0, 1.0) / sun[2]  # 1 on flat ground, > 1 facing the sun
    shade = np.clip(0.55 + 0.45 * lit, 0.6, 1.25)
    out: NDArray[np.uint8] = np.clip(tint * shade[..., None], 0, 255).astype(np.uint8)
    return out
