"""Figures of the energy analysis: matplotlib PNGs and the same data in a rerun 0.41 recording.

* ``range_vs_velocity.png``: the paper's Fig. "Range vs. velocity" (both modes, optima dashed).
* ``heatmap.png``: range difference rolling minus flying over slope x C_rr, zero contour in red.
* ``transition.png``: the slope at which the two ranges are equal, against C_rr.
* ``energy.rrd``: the curves on a ``speed_um_s`` timeline, the heat map as a tensor, the zero
  contour as line strips in (slope deg, C_rr), the PNGs, and a summary text document.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .sweep import HeatMap, RangeCurves

Array = NDArray[np.float64]


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_range_vs_velocity(curves: RangeCurves, path: Path, world: str) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 4.2), dpi=130)
    v = curves.speed_m_s
    ax.plot(v, curves.roll_range_m / 1e3, color="tab:blue", label="rolling pair (2 batteries)")
    ax.plot(v, curves.fly_range_m / 1e3, color="tab:orange", label="flying Cobot (1 battery each)")
    for best_v, best_r, color, name in (
        (curves.roll_best_speed_m_s, curves.roll_best_range_m, "tab:blue", "roll"),
        (curves.fly_best_speed_m_s, curves.fly_best_range_m, "tab:orange", "fly"),
    ):
        ax.axvline(best_v, color=color, linestyle="--", linewidth=1.0)
        ax.annotate(
            f"{name}: {best_r / 1e3:.1f} km at {best_v:.3f} m/s",
            (best_v, best_r / 1e3),
            textcoords="offset points",
            xytext=(6, 6),
            color=color,
            fontsize=8,
        )
    ax.set_xscale("log")
    ax.set_yscale("log")
    finite = np.concatenate([curves.roll_range_m, curves.fly_range_m]) / 1e3
    finite = finite[np.isfinite(finite) & (finite > 0)]
    if finite.size:
        ax.set_ylim(max(finite.min(), finite.max() * 1e-3), finite.max() * 2.0)
    ax.set_xlabel("speed along the slope (m/s)")
    ax.set_ylabel("range (km)")
    ax.set_title(
        f"Range vs. velocity on {world}: slope {curves.slope_deg:g} deg, C_rr {curves.crr:g}", fontsize=10
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower center")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def plot_heatmap(hm: HeatMap, path: Path, world: str, linear_width_km: float = 5.0) -> Path:
    """Range difference in km, coloured by asinh(d / linear_width) so both signs stay visible."""
    from matplotlib.colors import Normalize, TwoSlopeNorm

    plt = _pyplot()
    d = hm.diff_m / 1e3
    t = np.arcsinh(d / linear_width_km)
    fig, ax = plt.subplots(figsize=(7.0, 4.8), dpi=130)
    lo, hi = float(np.nanmin(t)), float(np.nanmax(t))
    norm = TwoSlopeNorm(vmin=lo, vcenter=0.0, vmax=hi) if lo < 0.0 < hi else Normalize(lo, hi)
    mesh = ax.pcolormesh(hm.slope_deg, hm.crr, t, cmap="RdBu_r", norm=norm, shading="auto")
    cbar = fig.colorbar(mesh, ax=ax)
    d_lo, d_hi = float(np.nanmin(d)), float(np.nanmax(d))
    ticks_km = [x for x in (-1000, -300, -100, -30, -10, -3, 0, 3, 10, 30, 100, 300, 1000, 3000)
                if d_lo <= x <= d_hi]  # fmt: skip
    cbar.set_ticks([float(np.arcsinh(x / linear_width_km)) for x in ticks_km])
    cbar.set_ticklabels([f"{x:g}" for x in ticks_km])
    cbar.set_label("range rolling - flying (km, asinh scale)")
    levels = [lv for lv in (-5.0, 10.0, 30.0, 100.0, 300.0, 1000.0) if d_lo < lv < d_hi]
    if levels:
        cs = ax.contour(hm.slope_deg, hm.crr, d, levels=levels, colors="k", linewidths=0.6, alpha=0.6)
        ax.clabel(cs, fmt="%g km", fontsize=7)
    if d_lo < 0.0 < d_hi:
        ax.contour(hm.slope_deg, hm.crr, d, levels=[0.0], colors="red", linewidths=2.0)
        note = "red: equal range; rolling better below the line, flying above"
    else:
        better = "rolling" if d_lo >= 0 else "flying"
        note = f"no sign change in this window: {better} better everywhere"
    ax.set_xlabel("slope (deg, uphill positive)")
    ax.set_ylabel("rolling resistance C_rr")
    ax.set_title(f"Advantage of rolling vs. flying on {world} (optimal speed per cell)\n{note}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def plot_transition(
    crr: Array, slope_deg: Array, window: tuple[float, float, float, float], path: Path
) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.0, 4.0), dpi=130)
    ax.plot(crr, slope_deg, color="red", marker=".", label="equal range (transition)")
    s0, s1, c0, c1 = window
    ax.fill_between([c0, c1], s0, s1, color="grey", alpha=0.2, label="paper's window")
    ax.set_xlabel("rolling resistance C_rr")
    ax.set_ylabel("slope (deg)")
    ax.set_title("Slope above which flying has the longer range", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def write_rrd(
    path: Path,
    curves: RangeCurves,
    hm: HeatMap,
    contour: list[tuple[float, float]],
    pngs: dict[str, Path],
    summary_md: str,
) -> Path:
    """The sweep's numbers in one .rrd (readable with ``rerun.chunk.RrdReader`` or the viewer)."""
    import rerun as rr

    rec = rr.RecordingStream("shapeshifter_energy")
    rec.save(path)
    rec.log("summary", rr.TextDocument(summary_md, media_type="text/markdown"), static=True)
    rec.log("range_vs_speed/roll_km", rr.SeriesLines(colors=[31, 119, 180], names="rolling"), static=True)
    rec.log("range_vs_speed/fly_km", rr.SeriesLines(colors=[255, 127, 14], names="flying"), static=True)
    for name in ("roll", "fly"):
        rec.log(
            f"range_vs_speed/{name}_optimum_km",
            rr.SeriesPoints(names=f"{name} optimum", marker_sizes=6.0),
            static=True,
        )
    for v, r_roll, r_fly in zip(curves.speed_m_s, curves.roll_range_m, curves.fly_range_m, strict=True):
        rec.set_time("speed_um_s", sequence=round(float(v) * 1e6))
        if np.isfinite(r_roll):
            rec.log("range_vs_speed/roll_km", rr.Scalars(float(r_roll) / 1e3))
        if np.isfinite(r_fly):
            rec.log("range_vs_speed/fly_km", rr.Scalars(float(r_fly) / 1e3))
    for name, v, r in (
        ("roll", curves.roll_best_speed_m_s, curves.roll_best_range_m),
        ("fly", curves.fly_best_speed_m_s, curves.fly_best_range_m),
    ):
        rec.set_time("speed_um_s", sequence=round(v * 1e6))
        rec.log(f"range_vs_speed/{name}_optimum_km", rr.Scalars(r / 1e3))
    rec.log(
        "heatmap/range_diff_km",
        rr.Tensor(np.ascontiguousarray(hm.diff_m / 1e3), dim_names=["crr", "slope"]),
        static=True,
    )
    if contour:
        strip = rr.LineStrips2D([np.asarray(contour)], colors=[255, 0, 0])
        rec.log("heatmap/zero_contour", strip, static=True)
    for name, png in pngs.items():
        rec.log(f"figures/{name}", rr.EncodedImage(path=png), static=True)
    rec.flush()
    rec.disconnect()
    return path
