"""The parameter set of an emulated Cobot (PX4 names and meanings) and the gains built from it.

Thrusts are fractions of the Cobot's maximum thrust, as PX4's MPC_THR_* (``cobot.max_thrust_total_N``,
32 N). On Titan a Cobot hovers at m g / T_max = 0.8 * 1.352 / 32 = 3.4 % of that, so MPC_THR_MIN
is far below PX4's 12 % default (which would be 3.5 hover weights). Controller gains are in
acceleration units (see ``rate_control``), so they do not depend on g.
"""

from __future__ import annotations

import math

from companion.airframe.geometry import cobot_rotors_B
from companion.airframe.params import Airframe
from sitl_models.vehicle.fc.attitude_control import AttitudeGains
from sitl_models.vehicle.fc.cascade import ControlGains
from sitl_models.vehicle.fc.dock_brake import DockBrakeGains
from sitl_models.vehicle.fc.mixer import build_mixer
from sitl_models.vehicle.fc.position_control import PositionGains
from sitl_models.vehicle.fc.rate_control import RateGains

from .params import ParamSpec, ParamStore, f, i

# Action codes of COM_OBL_RC_ACT (PX4 1.14): what offboard loss falls back to.
OBL_ACTIONS = {
    0: "Position (Hold here: no RC)",
    1: "Altitude (Hold here: no RC)",
    2: "Manual (Hold here: no RC)",
    3: "Return",
    4: "Land",
    5: "Hold",
    6: "Terminate",
    7: "Disarm",
}


def default_specs(cfg: Airframe, sysid: int) -> list[ParamSpec]:
    hover = cfg.cobot.mass_kg * cfg.world.gravity_m_s2 / cfg.cobot.max_thrust_total_N
    return [
        i(
            "MAV_SYS_ID",
            sysid,
            1,
            250,
            "MAVLink system id (takes effect after restart)",
            reboot_required=True,
        ),
        i("MAV_COMP_ID", 1, 1, 250, "MAVLink component id", readonly=True),
        f("MIS_TAKEOFF_ALT", 2.5, 0.5, 100.0, "takeoff altitude above home [m]"),
        f("NAV_ACC_RAD", 2.0, 0.05, 200.0, "mission waypoint acceptance radius, horizontal [m]"),
        f("NAV_MC_ALT_RAD", 0.8, 0.05, 200.0, "mission waypoint acceptance radius, vertical [m]"),
        f("MIS_YAW_ERR", 12.0, 0.0, 90.0, "mission waypoint heading acceptance [deg]"),
        i("GF_ACTION", 2, 0, 5, "geofence breach: 0 none, 1 warn, 2 Hold, 3 Return, 4 terminate, 5 Land"),
        f("GF_MAX_HOR_DIST", 0.0, 0.0, 10000.0, "geofence: max horizontal distance from home [m]; 0 off"),
        f("GF_MAX_VER_DIST", 0.0, 0.0, 10000.0, "geofence: max height above home [m]; 0 off"),
        f("COM_OF_LOSS_T", 1.0, 0.0, 60.0, "offboard setpoint loss timeout [s of vehicle time]"),
        f("COM_SPOOLUP_TIME", 1.0, 0.0, 30.0, "rotors idle this long after arming before a take-off [s]"),
        i(
            "COM_OBL_RC_ACT",
            0,
            0,
            7,
            "offboard loss action: " + ", ".join(f"{k} {v}" for k, v in OBL_ACTIONS.items()),
        ),
        f("COM_DISARM_LAND", 2.0, -1.0, 20.0, "auto-disarm this long after landing [s]; < 0 off"),
        f(
            "COM_DISARM_PRFLT",
            10.0,
            -1.0,
            60.0,
            "auto-disarm if armed on the ground without takeoff [s]; < 0 off",
        ),
        i(
            "COM_LOW_BAT_ACT",
            0,
            0,
            3,
            "battery failsafe: 0 warn, 1 Return at critical, 2 Land at emergency, 3 both",
        ),
        f("BAT_LOW_THR", 0.15, 0.12, 0.5, "low battery warning [fraction]"),
        f("BAT_CRIT_THR", 0.07, 0.05, 0.25, "critical battery [fraction]"),
        f("BAT_EMERGEN_THR", 0.05, 0.03, 0.1, "emergency battery [fraction]"),
        f("RTL_RETURN_ALT", 10.0, 0.0, 150.0, "Return: climb to this height above home first [m]"),
        f("MPC_XY_P", 0.95, 0.0, 2.0, "position P horizontal [1/s]"),
        f("MPC_Z_P", 1.0, 0.0, 2.0, "position P vertical [1/s]"),
        f("MPC_XY_VEL_P_ACC", 1.8, 1.2, 5.0, "velocity P horizontal [1/s]"),
        f("MPC_XY_VEL_I_ACC", 0.4, 0.0, 60.0, "velocity I horizontal [1/s^2]"),
        f(
            "MPC_XY_VEL_D_ACC",
            0.0,
            0.0,
            2.0,
            "velocity D horizontal [-] (0 on Titan: g is small, noise tilts)",
        ),
        f("MPC_Z_VEL_P_ACC", 4.0, 2.0, 15.0, "velocity P vertical [1/s]"),
        f("MPC_Z_VEL_I_ACC", 2.0, 0.2, 3.0, "velocity I vertical [1/s^2]"),
        f("MPC_Z_VEL_D_ACC", 0.0, 0.0, 2.0, "velocity D vertical [-]"),
        f(
            "MPC_XY_VEL_MAX",
            3.0,
            0.0,
            20.0,
            "horizontal speed limit [m/s] (Titan drag: ~1.2 m/s at 45 deg tilt)",
        ),
        f("MPC_XY_CRUISE", 1.0, 0.1, 20.0, "cruise speed of auto modes (Return, reposition) [m/s]"),
        f("MPC_Z_VEL_MAX_UP", 3.0, 0.5, 8.0, "climb rate limit [m/s]"),
        f("MPC_Z_VEL_MAX_DN", 1.5, 0.5, 4.0, "descent rate limit [m/s]"),
        f(
            "MPC_ACC_HOR",
            1.0,
            0.2,
            15.0,
            "auto-mode horizontal acceleration [m/s^2] (Titan: tilt 45 deg gives g)",
        ),
        f("MPC_ACC_UP_MAX", 2.0, 0.2, 15.0, "auto-mode upward acceleration [m/s^2]"),
        f("MPC_ACC_DOWN_MAX", 1.0, 0.2, 15.0, "auto-mode downward acceleration [m/s^2] (< g)"),
        f("MPC_TKO_SPEED", 1.5, 1.0, 5.0, "takeoff climb rate [m/s]"),
        f("MPC_TKO_RAMP_T", 3.0, 0.0, 5.0, "take-off thrust ramp: upward speed limit ramp time [s]"),
        f("MPC_LAND_SPEED", 0.7, 0.3, 4.0, "landing descent rate [m/s]"),
        f("MPC_TILTMAX_AIR", 45.0, 20.0, 89.0, "tilt limit [deg]"),
        f("MPC_TILTMAX_LND", 12.0, 5.0, 89.0, "tilt limit during the take-off ramp [deg]"),
        f("MPC_THR_MIN", 0.005, 0.0, 0.5, "minimum collective thrust in flight [fraction of max]"),
        f("MPC_THR_MAX", 1.0, 0.0, 1.0, "maximum collective thrust [fraction of max]"),
        f("MPC_THR_XY_MARG", 0.3, 0.0, 0.5, "horizontal thrust margin [fraction of max]"),
        f("MPC_THR_HOVER", hover, 0.0, 1.0, "hover thrust [fraction of max], m g / T_max", readonly=True),
        f("MC_ROLL_P", 6.5, 0.0, 12.0, "roll attitude P [1/s]"),
        f("MC_PITCH_P", 6.5, 0.0, 12.0, "pitch attitude P [1/s]"),
        f("MC_YAW_P", 1.5, 0.0, 5.0, "yaw attitude P [1/s]"),
        f("MC_ROLLRATE_P", 20.0, 0.0, 100.0, "roll rate P [rad/s^2 per rad/s]"),
        f("MC_ROLLRATE_I", 10.0, 0.0, 100.0, "roll rate I [rad/s^2 per rad]"),
        f("MC_ROLLRATE_D", 0.15, 0.0, 2.0, "roll rate D [-]"),
        f("MC_PITCHRATE_P", 20.0, 0.0, 100.0, "pitch rate P"),
        f("MC_PITCHRATE_I", 10.0, 0.0, 100.0, "pitch rate I"),
        f("MC_PITCHRATE_D", 0.15, 0.0, 2.0, "pitch rate D"),
        f("MC_YAWRATE_P", 6.0, 0.0, 50.0, "yaw rate P"),
        f("MC_YAWRATE_I", 4.0, 0.0, 50.0, "yaw rate I"),
        f("MC_ROLLRATE_MAX", 90.0, 0.0, 1800.0, "roll rate limit [deg/s]"),
        f("MC_PITCHRATE_MAX", 90.0, 0.0, 1800.0, "pitch rate limit [deg/s]"),
        f("MC_YAWRATE_MAX", 30.0, 0.0, 1800.0, "yaw rate limit [deg/s]"),
        i("MC_AIRMODE", 0, 0, 1, "airmode for roll/pitch (raise thrust to keep torque authority)"),
        f("IMU_GYRO_CUTOFF", 40.0, 0.0, 1000.0, "gyro low-pass cutoff [Hz]"),
        f("SIM_MOTOR_TO", 0.1, 0.01, 5.0, "direct motor command timeout [s of vehicle time]"),
        i(
            "SIM_DOCK_BRK",
            1,
            0,
            1,
            "docked and armed at a motor command timeout: brake the roll (fc/dock_brake)",
        ),
        f("SIM_DOCK_BRK_P", 1.0, 0.0, 10.0, "dock brake: rate P about body y [N m s/rad]"),
        f("SIM_DOCK_BRK_I", 1.0, 0.0, 10.0, "dock brake: rate I about body y [N m/rad]"),
        f("SIM_DOCK_BRK_A", 2.0, 0.1, 20.0, "dock brake: rate setpoint slew to zero [rad/s^2]"),
        f("SIM_DOCK_BRK_F", 1.0, 0.0, 1.9, "dock brake: thrust limit [fraction of the Cobot's weight]"),
        f("SIM_DOCK_BRK_DB", 0.002, 0.0, 0.1, "dock brake: rotors stop at rest below this torque [N m]"),
        f(
            "SIM_IDLE_FRAC",
            0.3,
            0.0,
            1.0,
            "idle rotor speed when armed on the ground [fraction of hover speed]",
        ),
        f(
            "SIM_DRAG_FF",
            1.0,
            0.0,
            1.5,
            "air drag fed forward in the velocity loop [fraction of the Cobot's drag model] (not PX4)",
        ),
    ]


def drag_feedforward_coefficients(cfg: Airframe, scale: float) -> tuple[float, float, float]:
    """1/2 C_d rho A of the flying Cobot's box faces (front w h, side 2l h, top 2l w), x ``scale``:
    the same box and coefficient the physics' drag uses (docs/physics.md, "Drag")."""
    c, p = cfg.cobot, cfg.pair
    k = 0.5 * c.drag_coefficient * cfg.world.air_density_kg_m3 * scale
    h, w, two_l = c.height_rotor_to_base_m, p.cylinder_width_m, 2.0 * p.cylinder_radius_m
    return (k * w * h, k * two_l * h, k * two_l * w)


def build_dock_brake(store: ParamStore, cfg: Airframe) -> DockBrakeGains:
    """The dock brake's gains from SIM_DOCK_BRK_* and this Cobot's geometry (its rotors' x)."""
    c, g = cfg.cobot, store.get
    xs = tuple(r.position_m[0] for r in cobot_rotors_B(c))
    return DockBrakeGains(
        p_Nm_s_rad=g("SIM_DOCK_BRK_P"),
        i_Nm_rad=g("SIM_DOCK_BRK_I"),
        accel_rad_s2=g("SIM_DOCK_BRK_A"),
        max_force_N=g("SIM_DOCK_BRK_F") * c.mass_kg * cfg.world.gravity_m_s2,
        deadband_Nm=g("SIM_DOCK_BRK_DB"),
        radius_m=cfg.pair.cylinder_radius_m,
        k_t=c.k_t(cfg.world),
        rotor_x_m=(xs[0], xs[1], xs[2], xs[3]),
    )


def make_store(cfg: Airframe, sysid: int) -> ParamStore:
    return ParamStore(default_specs(cfg, sysid))


def build_gains(store: ParamStore, cfg: Airframe, reversed_spin: bool) -> ControlGains:
    """ControlGains from the current parameter values and this Cobot's geometry."""
    c = cfg.cobot
    w = cfg.world
    t_max = c.max_thrust_total_N
    g = store.get
    position = PositionGains(
        p_xy=g("MPC_XY_P"),
        p_z=g("MPC_Z_P"),
        vel_p_xy=g("MPC_XY_VEL_P_ACC"),
        vel_i_xy=g("MPC_XY_VEL_I_ACC"),
        vel_d_xy=g("MPC_XY_VEL_D_ACC"),
        vel_p_z=g("MPC_Z_VEL_P_ACC"),
        vel_i_z=g("MPC_Z_VEL_I_ACC"),
        vel_d_z=g("MPC_Z_VEL_D_ACC"),
        vel_max_xy_m_s=g("MPC_XY_VEL_MAX"),
        vel_max_up_m_s=g("MPC_Z_VEL_MAX_UP"),
        vel_max_dn_m_s=g("MPC_Z_VEL_MAX_DN"),
        tilt_max_rad=math.radians(g("MPC_TILTMAX_AIR")),
        thrust_min_N=g("MPC_THR_MIN") * t_max,
        thrust_max_N=g("MPC_THR_MAX") * t_max,
        thrust_xy_margin_N=g("MPC_THR_XY_MARG") * t_max,
        drag_ff_N_s2_m2=drag_feedforward_coefficients(cfg, g("SIM_DRAG_FF")),
    )
    attitude = AttitudeGains(
        p=(g("MC_ROLL_P"), g("MC_PITCH_P"), g("MC_YAW_P")),
        rate_max_rad_s=(
            math.radians(g("MC_ROLLRATE_MAX")),
            math.radians(g("MC_PITCHRATE_MAX")),
            math.radians(g("MC_YAWRATE_MAX")),
        ),
    )
    rate = RateGains(
        p=(g("MC_ROLLRATE_P"), g("MC_PITCHRATE_P"), g("MC_YAWRATE_P")),
        i=(g("MC_ROLLRATE_I"), g("MC_PITCHRATE_I"), g("MC_YAWRATE_I")),
        d=(g("MC_ROLLRATE_D"), g("MC_PITCHRATE_D"), 0.0),
    )
    k_t = c.k_t(w)
    mixer = build_mixer(
        cobot_rotors_B(c, reversed_spin=reversed_spin),
        k_t,
        c.torque_to_thrust_m,
        c.max_thrust_rotor_N,
        c.min_rotor_speed_rad_s,
        airmode=store.get_int("MC_AIRMODE") == 1,
    )
    return ControlGains(
        position=position,
        attitude=attitude,
        rate=rate,
        mixer=mixer,
        inertia_kg_m2=c.inertia_flying_kg_m2,
        mass_kg=c.mass_kg,
        gravity_m_s2=w.gravity_m_s2,
        idle_speed_rad_s=g("SIM_IDLE_FRAC") * c.hover_rotor_speed_rad_s(w),
        gyro_cutoff_hz=g("IMU_GYRO_CUTOFF"),
    )
