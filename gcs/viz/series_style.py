"""How each time series is drawn: its legend names with units, colours and line widths (logged
once, static, as ``rr.SeriesLines``), so that every plot reads at a glance.

Rules: one hue per axis or rotor (x/p red, y/q green, z/r blue; rotors orange, teal, purple,
olive); a setpoint or command takes its measurement's hue, lighter and thinner (rerun 0.41 draws
no dashed lines); a model beside a measurement takes a different hue; one unit per plot.
"""

from __future__ import annotations

from . import entities as ent

Rgb = tuple[int, int, int]
Style = tuple[list[str], list[Rgb], float]  # names, colours, line width

AXES: tuple[Rgb, Rgb, Rgb] = ((215, 40, 40), (30, 150, 50), (40, 90, 230))
ROTORS: tuple[Rgb, Rgb, Rgb, Rgb] = ((235, 120, 0), (0, 150, 140), (150, 60, 200), (120, 120, 20))
MEASURED_W = 2.0
SETPOINT_W = 1.2


def lighter(c: Rgb, amount: float = 0.55) -> Rgb:
    """``c`` blended towards white: the setpoint's shade of its measurement's hue."""
    r, g, b = c
    return (
        round(r + (255 - r) * amount),
        round(g + (255 - g) * amount),
        round(b + (255 - b) * amount),
    )


def _vec(labels: tuple[str, str, str], unit: str, suffix: str = "", setpoint: bool = False) -> Style:
    colours = [lighter(c) if setpoint else c for c in AXES]
    return [f"{a}{suffix} [{unit}]" for a in labels], colours, SETPOINT_W if setpoint else MEASURED_W


PAIR: dict[str, Style] = {
    ent.PAIR_OMEGA: _vec(("x_P", "y_P (roll)", "z_P"), "rad/s"),
    ent.PAIR_OMEGA_SETPOINT: _vec(("x_P", "y_P (roll)", "z_P"), "rad/s", " setpoint", setpoint=True),
    ent.PAIR_ROLLED: (["rolled [m]"], [(235, 120, 0)], MEASURED_W),
    ent.PAIR_CONFIG: (["configuration [SHAPESHIFTER_CONFIG]"], [(120, 120, 120)], MEASURED_W),
    ent.GROUND_CRR: (["C_rr estimate [-]"], [(150, 60, 200)], MEASURED_W),
    ent.GROUND_CRR_SIGMA: (["C_rr sigma [-]"], [lighter((150, 60, 200))], SETPOINT_W),
}

# Per Cobot, by the name under ``cobot/N/`` (``entities.series``).
COBOT: dict[str, Style] = {
    "rates": _vec(("p", "q", "r"), "rad/s"),
    "rates_setpoint": _vec(("p", "q", "r"), "rad/s", " setpoint", setpoint=True),
    "gyro": _vec(("gyro x", "gyro y", "gyro z"), "rad/s"),
    "motors/measured": ([f"rotor {i} [rad/s]" for i in range(1, 5)], list(ROTORS), MEASURED_W),
    "motors/commanded": (
        [f"rotor {i} command [rad/s]" for i in range(1, 5)],
        [lighter(c) for c in ROTORS],
        SETPOINT_W,
    ),
    "power_W": (["measured [W]"], [(235, 120, 0)], MEASURED_W),
    "model_power_W": (["analytic model [W]"], [(40, 90, 230)], MEASURED_W),
    "battery/remaining_pct": (["remaining [%]"], [(30, 150, 50)], MEASURED_W),
    "battery/voltage_V": (["voltage [V]"], [(150, 60, 200)], MEASURED_W),
    "energy/measured_J": (["measured [J]"], [(235, 120, 0)], MEASURED_W),
    "energy/model_J": (["analytic model [J]"], [(40, 90, 230)], MEASURED_W),
    "energy/battery_J": (["battery counter [J]"], [(120, 120, 120)], SETPOINT_W),
    "altitude_m": (["altitude [m]"], [(40, 90, 230)], MEASURED_W),
    "speed_m_s": (["speed [m/s]"], [(0, 150, 140)], MEASURED_W),
    "mission/current_seq": (["mission item [seq]"], [(120, 120, 20)], MEASURED_W),
}


def link_styles(sysid: int, colour: Rgb, who: str) -> dict[str, Style]:
    """One system's link series (``entities.link``), in its own colour, named ``who``."""
    return {
        ent.link(sysid, "rate_hz"): ([f"{who} [msg/s]"], [colour], MEASURED_W),
        ent.link(sysid, "lost"): ([f"{who} lost [packets]"], [colour], MEASURED_W),
        ent.link(sysid, "heartbeat_age_s"): ([f"{who} heartbeat age [s]"], [colour], MEASURED_W),
    }


GCS_LINK: dict[str, Style] = {ent.LINK_REJECTED: (["rejected frames [count]"], [(120, 120, 120)], MEASURED_W)}
