"""The compiled world step: every body, every physics step, no I/O (``World.step`` calls it).

Order within one step of ``dt``: motor lags; the docked pair (free flight or rolling, then the
interface split check, then each docked Cobot's pose from the pair); each undocked Cobot (free
flight with touchdown on the terrain or on the base's face, rest with lift-off, or the dock-pose
manoeuvre); every ``G_POWER_EVERY`` steps the power model (held in between); the batteries
integrate the held power over the step.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from . import layout as L  # noqa: N812
from .contact import flip_step, lifts_off, terrain_plane, terrain_touchdown
from .docking import maybe_split, pem_pull_ned, sync_docked, top_contact, top_on_base_step
from .jit import jit
from .rigid_body import cobot_free_force, cobot_power_W, integrate_free, motor_lag
from .rolling import pair_free_step, pair_power, pair_touchdown, rolling_step

Arr = NDArray[np.float64]
IArr = NDArray[np.int64]


@jit
def _cobot_step(S: Arr, i: int, CP: Arr, ROT: Arr, G: Arr, TP: Arr, CNT: IArr, dt: float) -> None:
    mode = S[i, L.MODE]
    if mode == L.MODE_FLIPPING:
        flip_step(S, i, CP, G, TP, dt)
        return
    is_top = i == int(G[L.G_TOP])
    f, tau = cobot_free_force(S, i, CP, ROT, G)
    if mode == L.MODE_LANDED:
        if S[i, L.SUPPORT] >= 0.0:
            if not top_on_base_step(S, CP, G, CNT, f):
                return
        else:
            _, _, _, nx, ny, nz = terrain_plane(TP, S[i, L.PX], S[i, L.PX + 1])
            if not lifts_off(f, nx, ny, nz):
                return
        S[i, L.MODE] = L.MODE_FREE
        S[i, L.SUPPORT] = -1.0
    if is_top:
        px, py, pz = pem_pull_ned(S, CP, G)
        f = (f[0] + px, f[1] + py, f[2] + pz)
    integrate_free(S, i, CP[i, L.CP_MASS], CP[i, L.CP_JX], CP[i, L.CP_JY], CP[i, L.CP_JZ], f, tau, dt)
    other = np.inf
    if is_top:
        other = top_contact(S, CP, G, CNT)
        if S[i, L.MODE] != L.MODE_FREE:
            return
    terrain_touchdown(S, i, CP, G, TP, CNT, other)


@jit
def advance(
    S: Arr,
    CP: Arr,
    ROT: Arr,
    PROT: Arr,
    PMAP: IArr,
    G: Arr,
    TP: Arr,
    CNT: IArr,
    n_steps: int,
    dt: float,
) -> None:
    """Advance the world by ``n_steps`` fixed steps of ``dt`` seconds, in place."""
    nc = S.shape[0] - 1
    b = nc
    every = int(G[L.G_POWER_EVERY])
    for _ in range(n_steps):
        do_power = CNT[L.CNT_STEPS] % every == 0
        for i in range(nc):
            motor_lag(S, i, CP, dt)
        pair_mode = S[b, L.MODE]
        if pair_mode != L.PAIR_INACTIVE:
            if pair_mode == L.PAIR_ROLLING:
                top_fz = rolling_step(S, CP, PROT, PMAP, G, TP, dt)
            else:
                top_fz = pair_free_step(S, CP, PROT, PMAP, G, dt)
                pair_touchdown(S, G, TP)
            sync_docked(S, CP, G)
            split = maybe_split(S, CP, G, TP, CNT, top_fz)
            if not split and do_power:
                pair_power(S, CP, PROT, PMAP, G)
        else:
            split = False
        for i in range(nc):
            if S[i, L.MODE] != L.MODE_DOCKED and not (split and (i == PMAP[0, 0] or i == PMAP[4, 0])):
                _cobot_step(S, i, CP, ROT, G, TP, CNT, dt)
            if do_power and S[i, L.MODE] != L.MODE_DOCKED:
                S[i, L.POWER] = cobot_power_W(S, i, CP, ROT, G)
        for i in range(nc):
            S[i, L.ENERGY] += S[i, L.POWER] * dt
        CNT[L.CNT_STEPS] += 1
