"""Entity paths of the GCS's rerun recording: one place, shared by the recorder, the blueprint and
the tests that read recordings back."""

from __future__ import annotations

WORLD = "world"
TERRAIN = "world/terrain"
HOME = "world/home"
EVENTS = "events"  # the events' root: one child per level (events/WARN, ...)
STATUS = "status"
STATE = "state"


def events(level: str) -> str:
    """The TextLog of one level (``Level.value``: DEBUG, INFO, WARN, ERROR, CRITICAL)."""
    return f"events/{level}"


def status(name: str) -> str:
    """A status panel (TextDocument, markdown): ``cobot/N`` or ``pair``."""
    return f"status/{name}"


def state(owner: str, name: str) -> str:
    """A state lane (StateChange): ``state("cobot/1", "mode")``, ``state("pair", "configuration")``."""
    return f"state/{owner}/{name}"


def cobot_frame(sysid: int) -> str:
    """Transform3D of the Cobot (FRD body in world NED); its shell, thrust and PEMs are children."""
    return f"world/cobot/{sysid}"


def shell(sysid: int) -> str:
    return f"world/cobot/{sysid}/shell"


def thrust(sysid: int) -> str:
    return f"world/cobot/{sysid}/thrust"


def pem(sysid: int) -> str:
    return f"world/cobot/{sysid}/pem"


def cylinder(sysid: int) -> str:
    """The docked pair's cylinder, drawn in the base Cobot's frame while docked."""
    return f"world/cobot/{sysid}/cylinder"


def trail(sysid: int) -> str:
    return f"world/trail/{sysid}"


def plan(sysid: int) -> str:
    """The Cobot's plan (mission path; children items, fence, rally, current): ``plan_view.py``."""
    return f"world/plan/{sysid}"


def series(sysid: int, name: str) -> str:
    """Time series of one Cobot: rates, rates_setpoint, motors/measured, motors/commanded,
    power_W, model_power_W, battery/remaining_pct, battery/voltage_V, energy/battery_J,
    energy/measured_J, energy/model_J, altitude_m, speed_m_s, dock/holding_force_N."""
    return f"cobot/{sysid}/{name}"


def link(sysid: int, name: str) -> str:
    """Link health of one system: rate_hz, lost, heartbeat_age_s."""
    return f"link/{sysid}/{name}"


PAIR_OMEGA = "pair/omega_P_rad_s"
PAIR_OMEGA_SETPOINT = "pair/omega_setpoint_P_rad_s"
PAIR_ROLLED = "pair/rolled_distance_m"
PAIR_CONFIG = "pair/configuration"
GROUND_MAP = "world/ground/crr"  # the learnt C_rr along the track: points coloured by C_rr
ROUTE = "world/route"  # the planned route on the terrain, coloured by mode
ROUTE_PLANNED_J = "route/energy/planned_J"  # the plan's cumulative energy of both Cobots, run by run
ROUTE_MEASURED_J = "route/energy/measured_J"  # what both Cobots drew since the route's first run
FOCUS = "world/focus"  # where the cameras look: the pair's axis while docked, else the active Cobot
MARKS = "world/marks"  # mode, configuration and mission-phase changes where they happened
SCALE = "world/scale"  # scale bars (10 m, 50 m) by the Home-base
GROUND_CRR = "ground/crr"  # the companion's estimates over time
GROUND_CRR_SIGMA = "ground/crr_sigma"
LINK_REJECTED = "link/gcs/rejected_frames"
