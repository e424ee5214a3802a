"""Column layout of the arrays the compiled flight core works on (``fc.kernel``).

One float64 row per Cobot in ``V[cobot, column]`` holds everything the per-tick work reads and
writes: what was sensed this tick, the commander's continuous state (the Python ``Commander``
reads and writes the same columns through its properties), the setpoint the commander hands to
the cascade, the cascade's own state, its outputs and the direct motor commands. ``K[cobot,
column]`` holds the gains and the parameters the tick needs, packed from the ``ParamStore`` when a
parameter changes (``fc.gains.pack_gains``). Module-level ints are compile-time constants for
numba, as in ``physics.layout``. Booleans are 0.0 / 1.0; NaN means "not set" where the Python
code has ``None`` or NaN.
"""

from __future__ import annotations

# --- sensed this tick (the estimate, the IMU and the physics' contact flags) ---------------------
S_T = 0  # vehicle time, s
S_P = 1  # estimated position NED, m (3)
S_V = 4  # estimated velocity NED, m/s (3)
S_Q = 7  # estimated attitude q_ned_frd (4)
S_GYRO = 11  # IMU gyro FRD, rad/s (3)
S_ACC = 14  # IMU specific force FRD, m/s^2 (3)
S_ON_GROUND = 17
S_DOCKED = 18
S_DOCK_POSE = 19
S_BATTERY = 20  # remaining fraction 0..1

# --- the commander's continuous state (commander.Commander's properties) ------------------------
C_ARMED = 21
C_MODE = 22  # MODE_* below
C_ENGAGED = 23
C_LANDED = 24
C_LAND_SINCE = 25  # NaN: the land detector's transition condition is not met
C_FLOWN = 26  # flown since arming
C_ARMED_T = 27
C_LANDED_T = 28
C_OFB_T = 29  # time of the last offboard signal (-inf: none yet)
C_OFB_KIND = 30  # SP_NONE or the SP_* kind of the last offboard setpoint
C_OFB = 31  # its values (NSP, packed as the setpoint section below)
C_BAT_LEVEL = 42  # 0 ok, 1 low, 2 critical, 3 emergency
C_LAST_THRUST = 43  # the cascade's collective thrust setpoint of the last tick, N
C_TKO_PHASE = 44  # takeoff.TakeoffPhase
C_TKO_ARMED_T = 45
C_TKO_PROGRESS = 46
C_CON_UP = 47  # this tick's constraints (position_control.Constraints): speed up limit, m/s
C_CON_TMIN = 48  # thrust floor, N (NaN: the gains')
C_CON_TILT = 49  # tilt limit, rad (NaN: the gains')
C_AUTO = 50  # 1.0: an auto-mode target and reference exist
C_TARGET = 51  # (3) NED, m
C_REF_P = 54  # (3) the auto reference (auto_reference.Reference)
C_REF_V = 57  # (3)
C_REF_A = 60  # (3)
C_RTL_PHASE = 63  # RTL_* below

# --- the setpoint the commander hands to the cascade this tick -----------------------------------
SP_KIND = 64
SP = 65  # NSP values: trajectory p(3) v(3) a(3) yaw yawspeed | attitude q(4) thrust yaw_ff |
#          rates w(3) thrust
NSP = 11

# --- the cascade's state (cascade.ControlState) ---------------------------------------
X_VEL_INT = 76  # (3) velocity integrator, m/s^2
X_V_PREV_OK = 79
X_V_PREV = 80  # (3)
X_V_DOT = 83  # (3) low-passed velocity derivative
X_RATE_INT = 86  # (3) rate integrator, rad/s^2
X_W_PREV_OK = 89
X_W_PREV = 90  # (3)
X_GYRO_LP_OK = 93
X_GYRO_LP = 94  # (3)
X_YAW_HOLD = 97  # NaN: none
X_SAT_RP = 98
X_SAT_YAW = 99

# --- the cascade's output this tick (cascade.ControlOutput) ---------------------------
O_N = 100  # (4) rotor speed commands, PX4 order, rad/s
O_THRUST = 104  # collective thrust the allocation delivers, N
O_TORQUE = 105  # (3) N m
O_RATE_SP = 108  # (3) rad/s
O_Q_SP_OK = 111
O_Q_SP = 112  # (4)
O_THRUST_SP = 116  # collective thrust the cascade asked for, N

# --- direct motor commands (motor_direct.MotorDirect) -------------------------------------------
M_ACTIVE = 117
M_STOPPED = 118
M_LAST_T = 119
M_N = 120  # (4) rad/s

# --- what the tick did ----------------------------------------------------------------------------
T_PYTHON = 124  # 1.0: this tick needs the Python commander (an event); nothing else was changed
C_HOME = 125  # (3) the commander's home, NED m (HOME_POSITION, GLOBAL_POSITION_INT.relative_alt)
M_BRAKE = 128  # 1.0: the dock brake drives the rotors (fc/dock_brake.py): its tick runs in Python
NV = 129

# --- modes (the order of px4_modes.FlightMode), setpoint kinds, RTL phases, take-off phases -------
MODE_HOLD = 0
MODE_TAKEOFF = 1
MODE_LAND = 2
MODE_RTL = 3
MODE_OFFBOARD = 4
MODE_MISSION = 5  # and every mode after it: the Python commander flies them (its navigator)
SP_NONE = 0
SP_TRAJECTORY = 1
SP_ATTITUDE = 2
SP_RATES = 3
SP_IDLE = 4
SP_STOP = 5
RTL_NONE = 0
RTL_CLIMB = 1
RTL_RETURN = 2
RTL_LAND = 3
TKO_DISARMED = 0
TKO_SPOOLUP = 1
TKO_READY = 2
TKO_RAMPUP = 3
TKO_FLIGHT = 4

# --- gains and parameters K[cobot, column] ----------------------------------------------------------
K_P_XY = 0  # position_control.PositionGains, in its field order
K_P_Z = 1
K_VEL_P_XY = 2
K_VEL_I_XY = 3
K_VEL_D_XY = 4
K_VEL_P_Z = 5
K_VEL_I_Z = 6
K_VEL_D_Z = 7
K_VEL_MAX_XY = 8
K_VEL_MAX_UP = 9
K_VEL_MAX_DN = 10
K_TILT_MAX = 11
K_THR_MIN = 12
K_THR_MAX = 13
K_THR_XY_MARG = 14
K_DRAG_FF = 15  # (3)
K_ATT_P = 18  # (3) attitude_control.AttitudeGains
K_RATE_MAX = 21  # (3)
K_RATE_P = 24  # (3) rate_control.RateGains
K_RATE_I = 27  # (3)
K_RATE_D = 30  # (3)
K_RATE_FF = 33  # (3)
K_RATE_INT_LIM = 36  # (3)
K_MIX_A = 39  # (16) mixer.Mixer.a_rows, row-major
K_MIX_AINV = 55  # (16) a_inv_rows
K_MIX_KT = 71
K_MIX_FMIN = 72
K_MIX_FMAX = 73
K_MIX_AIRMODE = 74
K_INERTIA = 75  # (3)
K_MASS = 78
K_GRAV = 79
K_IDLE_N = 80
K_GYRO_CUTOFF = 81
# commander parameters (vehicle_params names)
K_HOVER_N = 82  # hover thrust, N (m g)
K_OF_LOSS_T = 83
K_BAT_LOW = 84
K_BAT_CRIT = 85
K_BAT_EMERG = 86
K_DISARM_LAND = 87
K_DISARM_PRFLT = 88
K_SPOOLUP = 89
K_TKO_SPEED = 90
K_TKO_RAMP = 91
K_Z_VEL_MAX_UP = 92
K_Z_VEL_P_ACC = 93
K_IDLE_FRAC = 94
K_TILT_LND = 95  # rad
K_XY_CRUISE = 96
K_XY_VEL_MAX = 97
K_Z_VEL_MAX_DN = 98
K_ACC_HOR = 99
K_ACC_UP = 100
K_ACC_DOWN = 101
K_LAND_SPEED = 102
K_MOTOR_TO = 103
K_N_MIN = 104  # the physics' rotor speed limits (World.set_rotor_speed_cmd clamps to them)
K_N_MAX = 105
K_INDEX = 106  # the Cobot's index in the world (its row of the physics' S)
# telemetry constants (vehicle.Vehicle): the geodesy origin (geodesy.GeoOrigin), the maximum thrust
K_LAT0 = 107
K_LON0 = 108
K_ALT0 = 109
K_RADIUS = 110
K_MAX_THRUST = 111
K_SYSID = 112
K_COMPID = 113
NK = 114
