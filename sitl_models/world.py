"""``World``: the SITL physics of several Cobots and their docked pair (implements ``WorldLike``).

Pure and deterministic: no I/O, no sleeping, an explicit clock. ``step(dt_s)`` advances in fixed
physics steps (``StepOptions.physics_dt_s``, 1 kHz by default) through the compiled kernel
(``physics.kernel.advance``); the equations and their paper references are in docs/physics.md.

Roles: Cobot ``top_index`` (default 0, sysid 1) is the one that flies onto the other, with PX4's
quad-X propeller spins; Cobot ``base_index`` (default 1, sysid 2) lies in dock pose to be docked
onto and has every propeller spin reversed (``companion.airframe.geometry``). Other Cobots only fly.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from math import isfinite as _isfinite

import numpy as np
from numpy.typing import NDArray

from companion.airframe import Airframe

from .physics import layout as L  # noqa: N812
from .physics.battery import battery_state
from .physics.contact import readout, rest_hold, terrain_plane
from .physics.docking import latch, sync_docked, top_gap_and_alignment
from .physics.kernel import advance
from .physics.pack import StepOptions, cobot_params, cobot_rotor_table, global_params, pair_tables
from .physics.quat import from_rotvec, rotate
from .physics.requests import RequestLimits, refuse_dock_pose, refuse_release
from .physics.sense import NSTREAM, sense
from .sensors import BLOCK as SENSOR_BLOCK
from .sensors import CobotSensors, SensorNoise
from .terrain import FlatTerrain, Terrain
from .world_api import (
    CobotState,
    DockPhase,
    DockStatus,
    Estimate,
    ImuSample,
    PemSideState,
    Refusal,
    Vec3,
    Vec4,
)


def _rotate_inv(
    qw: float, qx: float, qy: float, qz: float, vx: float, vy: float, vz: float
) -> tuple[float, float, float]:
    """q^-1 v q in plain Python (as ``physics.quat.rotate_inv``, without the compiled dispatch)."""
    qx, qy, qz = -qx, -qy, -qz
    tx = 2.0 * (qy * vz - qz * vy)
    ty = 2.0 * (qz * vx - qx * vz)
    tz = 2.0 * (qx * vy - qy * vx)
    return (
        vx + qw * tx + (qy * tz - qz * ty),
        vy + qw * ty + (qz * tx - qx * tz),
        vz + qw * tz + (qx * ty - qy * tx),
    )


class World:
    """Cobots on a terrain. Implements ``world_api.WorldLike``; see the module doc for roles."""

    def __init__(
        self,
        cfg: Airframe,
        terrain: Terrain | None = None,
        cobot_count: int = 2,
        seed: int = 0,
        initial_positions_ned_m: Sequence[Vec3] | None = None,
        initial_yaw_rad: Sequence[float] | None = None,
        initial_rotor_speed_rad_s: Sequence[Vec4] | None = None,
        base_index: int = 1,
        top_index: int = 0,
        start_docked: bool = False,
        initial_pair_roll_rate_rad_s: float = 0.0,
        options: StepOptions | None = None,
        sensor_noise: SensorNoise | None = None,
        limits: RequestLimits | None = None,
    ) -> None:
        if cobot_count < 1:
            raise ValueError(f"cobot_count must be >= 1, got {cobot_count}")
        has_pair = cobot_count >= 2
        if has_pair and not (
            0 <= top_index < cobot_count and 0 <= base_index < cobot_count and top_index != base_index
        ):
            raise ValueError(f"top_index {top_index} and base_index {base_index}: need two distinct Cobots")
        self.cfg = cfg
        self.terrain: Terrain = terrain if terrain is not None else FlatTerrain()
        self.options = options or StepOptions()
        self.limits = limits or RequestLimits()
        self.top_index = top_index if has_pair else -1
        self.base_index = base_index if has_pair else -1
        self._n = cobot_count
        self._dt = self.options.physics_dt_s
        if not (math.isfinite(self._dt) and 0.0 < self._dt <= 0.01):
            raise ValueError(f"physics_dt_s must be in (0, 0.01] s, got {self._dt}")
        self._S = np.zeros((cobot_count + 1, L.NCOL))
        self._CP = cobot_params(cfg, cobot_count)
        self._ROT = cobot_rotor_table(cfg, cobot_count, self.base_index)
        self._PROT, self._PMAP = pair_tables(cfg, self.top_index, self.base_index)
        self._G = global_params(cfg, self.top_index, self.base_index, self.options)
        self._TP = np.ascontiguousarray(self.terrain.params, dtype=np.float64)
        self._CNT = np.zeros(L.NCNT, dtype=np.int64)
        self._g = float(self._G[L.G_GRAV])
        self._steps = 0  # mirror of CNT[CNT_STEPS], kept in Python for the hot path
        self._t_target_s = 0.0
        self._limits = [
            (float(self._CP[i, L.CP_NMIN]), float(self._CP[i, L.CP_NMAX])) for i in range(cobot_count)
        ]
        self._cmd_views = [self._S[i, L.C0 : L.C0 + 4] for i in range(cobot_count)]
        self._args = (self._S, self._CP, self._ROT, self._PROT, self._PMAP, self._G, self._TP, self._CNT)
        self.nan_commands = 0  # rotor commands with NaN/inf entries (treated as 0)
        noise = sensor_noise or SensorNoise()
        self._NZ = np.empty((cobot_count, NSTREAM, SENSOR_BLOCK))
        self._NPOS = np.zeros((cobot_count, NSTREAM), dtype=np.int64)
        self._sensors = [CobotSensors(noise, seed, i, self._NZ[i], self._NPOS[i]) for i in range(cobot_count)]
        self._BIAS = np.array([[*c.gyro_bias_B_rad_s, *c.accel_bias_B_m_s2] for c in self._sensors])
        self._SD = np.array(
            [noise.gyro_noise_rad_s, noise.accel_noise_m_s2, noise.position_noise_m,
             noise.velocity_noise_m_s, noise.attitude_noise_rad]
        )  # fmt: skip
        self._capacity_J = cfg.cobot.battery.energy_J
        self._sense_left = 0  # sense() calls before a noise block may run out (0: check)
        self._place(initial_positions_ned_m, initial_yaw_rad)
        for i, speeds in enumerate(initial_rotor_speed_rad_s or ()):
            self.set_rotor_speed_cmd(i, speeds)
            self._S[i, L.N0 : L.N0 + 4] = self._S[i, L.C0 : L.C0 + 4]
        if start_docked:
            if not has_pair:
                raise ValueError("start_docked needs at least two Cobots")
            self._start_docked(initial_pair_roll_rate_rad_s)

    # --- set-up --------------------------------------------------------------------------------
    def _place(self, positions: Sequence[Vec3] | None, yaws: Sequence[float] | None) -> None:
        S = self._S
        for i in range(self._n):
            p = positions[i] if positions is not None else (0.0, 1.0 * i, 0.0)
            yaw = yaws[i] if yaws is not None else 0.0
            if not all(math.isfinite(x) for x in (*p, yaw)):
                raise ValueError(f"Cobot {i}: initial position/yaw must be finite, got {p}, {yaw}")
            q = from_rotvec(0.0, 0.0, yaw)
            S[i, L.QW : L.QW + 4] = q
            S[i, L.PX : L.PX + 3] = p
            S[i, L.SUPPORT] = -1.0
            S[i, L.PEM_ENGAGED] = 1.0  # unpowered PEMs hold
            gx, gy, gz, nx, ny, nz = terrain_plane(self._TP, p[0], p[1])
            height = (gz - p[2]) * -nz  # CoM above the surface along the normal (approx.)
            if height > self._CP[i, L.CP_FACE] + 1e-3:
                S[i, L.MODE] = L.MODE_FREE
            else:
                rest_hold(S, i, self._CP, gx, gy, gz, nx, ny, nz, False)
        S[self._n, L.QW] = 1.0

    def _start_docked(self, roll_rate_rad_s: float) -> None:
        """The pair docked on the ground at the base's position, rolling at the given rate about y_P."""
        S, base = self._S, self.base_index
        gx, gy, gz, nx, ny, nz = terrain_plane(self._TP, S[base, L.PX], S[base, L.PX + 1])
        rest_hold(S, base, self._CP, gx, gy, gz, nx, ny, nz, True)
        latch(S, self._CP, self._G, self._CNT)
        self._CNT[L.CNT_LATCHES] = 0
        b = self._n
        S[b, L.VX : L.VX + 3] = 0.0
        yx, yy, yz = rotate(S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3], 0.0, 1.0, 0.0)
        # v = w l (y x n): the no-slip velocity of the axis
        ex, ey, ez = yy * nz - yz * ny, yz * nx - yx * nz, yx * ny - yy * nx
        v = roll_rate_rad_s * self._G[L.G_PAIR_L]
        S[b, L.VX], S[b, L.VX + 1], S[b, L.VX + 2] = v * ex, v * ey, v * ez
        S[b, L.WX + 1] = roll_rate_rad_s
        sync_docked(S, self._CP, self._G)

    # --- WorldLike -----------------------------------------------------------------------------
    @property
    def t_s(self) -> float:
        return self._steps * self._dt

    @property
    def cobot_count(self) -> int:
        return self._n

    @property
    def physics_dt_s(self) -> float:
        return self._dt

    @property
    def phase(self) -> DockPhase:
        return DockPhase.DOCKED if self._S[self._n, L.MODE] != L.PAIR_INACTIVE else DockPhase.APART

    def step(self, dt_s: float) -> None:
        """Advance by dt_s in fixed physics steps; a remainder below one step carries over."""
        if not (math.isfinite(dt_s) and dt_s >= 0.0):
            raise ValueError(f"step: dt_s must be finite and >= 0, got {dt_s}")
        self._t_target_s += dt_s
        n = math.floor(self._t_target_s / self._dt + 1e-6) - self._steps
        if n > 0:
            advance(*self._args, n, self._dt)
            self._steps += n

    def _check(self, index: int) -> None:
        if not 0 <= index < self._n:
            raise IndexError(f"Cobot index {index} out of range 0..{self._n - 1}")

    def set_rotor_speed_cmd(self, index: int, n_cmd_rad_s: Vec4) -> None:
        """Command Cobot ``index``'s rotor speeds (PX4 order, rad/s), clamped to its limits.

        NaN or infinite entries are treated as 0 and counted in ``counters["nan_commands"]``.
        (Hot path: called for every Cobot at up to 1 kHz, so it is written for speed.)
        """
        try:
            lo, hi = self._limits[index]
        except IndexError:
            self._check(index)
            raise
        if index < 0:
            self._check(index)
        try:
            a, b, c, d = n_cmd_rad_s
        except (TypeError, ValueError):
            raise ValueError(f"Cobot {index}: need 4 rotor speeds, got {n_cmd_rad_s!r}") from None
        if not (_isfinite(a) and _isfinite(b) and _isfinite(c) and _isfinite(d)):
            self.nan_commands += 1
            a, b, c, d = (x if _isfinite(x) else 0.0 for x in (a, b, c, d))
        self._cmd_views[index][:] = (
            lo if a < lo else hi if a > hi else a,
            lo if b < lo else hi if b > hi else b,
            lo if c < lo else hi if c > hi else c,
            lo if d < lo else hi if d > hi else d,
        )

    def rotor_speed_limits_rad_s(self, index: int) -> tuple[float, float]:
        self._check(index)
        return float(self._CP[index, L.CP_NMIN]), float(self._CP[index, L.CP_NMAX])

    # Read-outs work on one ``tolist()`` of the row and at most one compiled call: each call of a
    # compiled function from Python costs a dispatch (~0.5 us), more than the arithmetic here.
    def _specific_force_B(self, r: list[float]) -> Vec3:
        """What an ideal accelerometer reads: (a - g) in the body frame."""
        return _rotate_inv(
            r[L.QW], r[L.QW + 1], r[L.QW + 2], r[L.QW + 3], r[L.AX], r[L.AX + 1], r[L.AX + 2] - self._g
        )

    def cobot_state(self, index: int) -> CobotState:
        self._check(index)
        r = self._S[index].tolist()
        mode = r[L.MODE]
        docked = mode == L.MODE_DOCKED
        rolling = docked and self._S[self._n, L.MODE] == L.PAIR_ROLLING
        sx, sy, sz, clearance = readout(self._S, self._CP, self._G, self._TP, index)
        return CobotState(
            t_s=self.t_s,
            p_ned_m=(r[L.PX], r[L.PX + 1], r[L.PX + 2]),
            v_ned_m_s=(r[L.VX], r[L.VX + 1], r[L.VX + 2]),
            q_ned_frd=(r[L.QW], r[L.QW + 1], r[L.QW + 2], r[L.QW + 3]),
            omega_B_rad_s=(r[L.WX], r[L.WX + 1], r[L.WX + 2]),
            specific_force_B_m_s2=(sx, sy, sz),
            rotor_speed_rad_s=(r[L.N0], r[L.N0 + 1], r[L.N0 + 2], r[L.N0 + 3]),
            on_ground=mode in (L.MODE_LANDED, L.MODE_FLIPPING) or bool(rolling),
            dock_pose=r[L.DOCK_POSE] > 0.5 and mode != L.MODE_FLIPPING,
            docked=docked,
            partner_index=self._partner(index) if docked else -1,
            height_above_ground_m=clearance,
            battery=battery_state(self.cfg.cobot.battery, r[L.ENERGY], r[L.POWER]),
        )

    def _partner(self, index: int) -> int:
        return self.base_index if index == self.top_index else self.top_index

    @property
    def S(self) -> NDArray[np.float64]:
        """The flat state (``physics.layout``). The compiled vehicle tick writes the rotor commands
        into its ``C0 .. C0+3`` columns, clamped as ``set_rotor_speed_cmd`` does; nothing else."""
        return self._S

    def sense(self, out: NDArray[np.float64], indices: NDArray[np.int64]) -> None:
        """For each ``j``, what Cobot ``indices[j]``'s flight controller senses now into
        ``out[j, :NSENSE]`` (``physics.sense``): the same draws as ``imu`` and ``estimate``."""
        if self._sense_left <= 0:
            for c in self._sensors:
                c.refill_exhausted()
            self._sense_left = min(c.triples_left() for c in self._sensors)
        sense(
            self._S,
            self._G,
            self._NZ,
            self._NPOS,
            self._SD,
            self._BIAS,
            indices,
            out,
            self.t_s,
            self._capacity_J,
        )
        self._sense_left -= 1

    def imu(self, index: int) -> ImuSample:
        self._check(index)
        self._sense_left = 0
        r = self._S[index].tolist()
        omega = (r[L.WX], r[L.WX + 1], r[L.WX + 2])
        return self._sensors[index].imu(self.t_s, omega, self._specific_force_B(r))

    def estimate(self, index: int) -> Estimate:
        self._check(index)
        self._sense_left = 0
        r = self._S[index].tolist()
        return self._sensors[index].estimate(
            self.t_s,
            (r[L.PX], r[L.PX + 1], r[L.PX + 2]),
            (r[L.VX], r[L.VX + 1], r[L.VX + 2]),
            (r[L.QW], r[L.QW + 1], r[L.QW + 2], r[L.QW + 3]),
        )

    def _top_on_base(self) -> bool:
        return bool(self.top_index >= 0 and self._S[self.top_index, L.SUPPORT] == float(self.base_index))

    def dock_status(self, index: int) -> DockStatus:
        self._check(index)
        r = self._S[index]
        docked = bool(r[L.MODE] == L.MODE_DOCKED)
        in_pair = index in (self.top_index, self.base_index)
        contact = docked or (in_pair and self._top_on_base())
        half = 0.5 * float(r[L.PEM_FORCE])
        side = PemSideState(engaged=bool(r[L.PEM_ENGAGED] > 0.5), contact=contact, holding_force_N=half)
        return DockStatus(
            sides=(side, side),
            partner_index=self._partner(index) if (docked or contact) else -1,
            docked=docked,
            dock_pose=bool(r[L.DOCK_POSE] > 0.5 and r[L.MODE] != L.MODE_FLIPPING),
        )

    def set_pem(self, index: int, engage: bool) -> Refusal | None:
        """Engage (unpower: hold) or release (power) Cobot ``index``'s PEMs.

        Releasing a docked Cobot's PEMs opens the interface (either Cobot suffices); the pair
        splits when the top then lifts off. Refused while the pair rolls, moves or is not upright.
        """
        self._check(index)
        if not engage:
            reason = refuse_release(self._S, index, self.limits, self._pair_tilt_deg())
            if reason is not None:
                return Refusal(reason)
        self._S[index, L.PEM_ENGAGED] = 1.0 if engage else 0.0
        return None

    def _pair_tilt_deg(self) -> float:
        """Angle between z_P (the top Cobot's side) and up."""
        r = self._S[self._n]
        _, _, zz = rotate(r[L.QW], r[L.QW + 1], r[L.QW + 2], r[L.QW + 3], 0.0, 0.0, 1.0)
        return math.degrees(math.acos(max(-1.0, min(1.0, -zz))))

    def set_dock_pose(self, index: int, dock_pose: bool) -> Refusal | None:
        """Turn the landed, stopped base Cobot onto its shell (True) or back on its feet (False)."""
        self._check(index)
        r = self._S[index]
        if r[L.MODE] == L.MODE_LANDED and bool(r[L.DOCK_POSE] > 0.5) == dock_pose and r[L.SUPPORT] < 0:
            return None
        reason = refuse_dock_pose(
            self._S, self._CP, index, dock_pose, self.base_index, self.limits, self._top_on_base()
        )
        if reason is not None:
            return Refusal(reason)
        r[L.FQ0 : L.FQ0 + 4] = r[L.QW : L.QW + 4]
        r[L.FLIP_S] = 0.0
        r[L.FLIP_DIR] = 1.0 if dock_pose else -1.0
        r[L.MODE] = L.MODE_FLIPPING
        return None

    def terrain_height_m(self, north_m: float, east_m: float) -> float:
        return self.terrain.height_m(north_m, east_m)

    # --- diagnostics -----------------------------------------------------------------------------
    @property
    def counters(self) -> dict[str, int]:
        """Event counts since start: steps, latches, splits, touchdowns (airborne -> on the ground,
        docs/physics.md), hard landings, rejected latches, NaN rotor commands."""
        c = self._CNT
        return {
            "steps": int(c[L.CNT_STEPS]),
            "latches": int(c[L.CNT_LATCHES]),
            "splits": int(c[L.CNT_SPLITS]),
            "touchdowns": int(c[L.CNT_TOUCHDOWNS]),
            "hard_landings": int(c[L.CNT_HARD_LANDINGS]),
            "rejected_latches": int(c[L.CNT_REJECTED_LATCH]),
            "nan_commands": self.nan_commands,
        }

    def docking_alignment(self) -> tuple[bool, float, bool]:
        """(top over the base's face, face gap in m, within funnel tolerance) for the pair."""
        if self.top_index < 0:
            raise ValueError("no pair: this world has a single Cobot")
        over, gap, aligned = top_gap_and_alignment(self._S, self._CP, self._G)
        return bool(over), float(gap), bool(aligned)
