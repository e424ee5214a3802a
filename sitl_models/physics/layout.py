"""Column layout of the state and parameter arrays the compiled step works on.

The world's state is one float64 array ``S[body, column]``: rows ``0 .. cobot_count-1`` are the
Cobots, the last row is the docked pair (frame P). Keeping it flat lets the 1 kHz step run as
compiled scalar code (``physics.jit``); ``world.World`` is the typed face over it. Module-level
ints are compile-time constants for numba.
"""

from __future__ import annotations

# --- body state, shared by Cobot rows and the pair row -----------------------------------------
PX = 0  # position NED, m (Cobot: its CoM; pair: the cylinder axis centre = P origin)
VX = 3  # velocity NED, m/s
QW = 6  # attitude quaternion (w, x, y, z), body -> NED
WX = 10  # body rates in the row's own body frame (Cobot FRD or P), rad/s
AX = 13  # CoM acceleration NED of the last step, m/s^2 (for the accelerometer)
ALX = 16  # angular acceleration in the body frame of the last step, rad/s^2
MODE = 19
# --- Cobot rows only ------------------------------------------------------------------------------
N0 = 20  # 4 actual rotor speeds after the motor lag, PX4 order, rad/s
C0 = 24  # 4 commanded rotor speeds (already clamped), rad/s
ENERGY = 28  # electrical energy drawn since start, J
POWER = 29  # electrical power of the last power evaluation (held between evaluations), W
DOCK_POSE = 30  # 1.0: lying on its shell, propellers down, docking face up
FLIP_S = 31  # progress of a dock-pose manoeuvre 0..1 (MODE_FLIPPING)
FLIP_DIR = 32  # +1 turning into dock pose, -1 turning back onto its feet
FQ0 = 33  # attitude at the start of the manoeuvre (4 values)
SUPPORT = 37  # -1: resting on the terrain; k >= 0: resting on Cobot k's docking face
PEM_ENGAGED = 38  # 1.0: PEMs unpowered (holding); 0.0: powered (released)
PEM_FORCE = 39  # PEM force acting on this Cobot now, N
AIRBORNE = 40  # 1.0: has been clear of every support by more than G_AIRBORNE_M since it last rested
NCOL = 41

# --- modes ---------------------------------------------------------------------------------------
MODE_FREE = 0.0  # 6-DoF rigid body in the air
MODE_LANDED = 1.0  # at rest on a support (terrain or the base Cobot's face)
MODE_FLIPPING = 2.0  # kinematic dock-pose manoeuvre on the ground
MODE_DOCKED = 3.0  # part of the pair: pose derived from the pair row
PAIR_INACTIVE = 0.0
PAIR_FREE = 1.0  # docked pair in the air (6-DoF)
PAIR_ROLLING = 2.0  # docked pair rolling without slipping about y_P on the terrain

# --- per-Cobot parameters CP[cobot, column] -------------------------------------------------------
CP_MASS = 0
CP_JX = 1
CP_JY = 2
CP_JZ = 3
CP_KT = 4
CP_KTAU = 5
CP_TAU_M = 6
CP_NMIN = 7
CP_NMAX = 8
CP_CD = 9
CP_DRAG_H = 10  # h of A = (h|cos a| + 2l|sin a|) w: rotor-to-base height of a flying Cobot
CP_L = 11  # shell radius l (also half the base length)
CP_W = 12  # width w
CP_FACE = 13  # docking face below the CoM along +z_B, m (= h_rotor_to_rotor / 4, see docs)
CP_DISC = 14  # rotor disc area, m^2
CP_EFF = 15  # eta_p eta_m eta_c
CP_HOVER_N = 16  # hover rotor speed, rad/s (for the "motors stopped" check)
NCP = 17

# --- global parameters G[column] ------------------------------------------------------------------
G_GRAV = 0
G_RHO = 1
G_POWER_EVERY = 2  # evaluate the power model every k physics steps (value held in between)
G_FLIP_TIME = 3  # duration of the dock-pose manoeuvre, s
G_TOP = 4  # index of the top Cobot (PX4 spin), -1 if no pair
G_BASE = 5  # index of the base Cobot (reversed spin)
G_PAIR_MASS = 6
G_PJX = 7
G_PJY = 8
G_PJZ = 9
G_PAIR_L = 10
G_PAIR_W = 11
G_PAIR_H = 12  # rotor-to-rotor height: the h of the pair's drag area
G_CRR = 13
G_PEM_FORCE = 14  # holding force of the whole interface when engaged, N
G_CAPTURE = 15
G_FUNNEL_M = 16
G_FUNNEL_RAD = 17
G_HARD_LANDING = 18  # touchdown speed above which a landing is counted as hard, m/s
G_STICK_RAD_S = 19  # a rolling pair below this rate with too little drive sticks
G_AIRBORNE_M = 20  # clearance above its support that makes a free Cobot airborne (touchdowns count)
NG = 21

# --- rotor tables ROT[cobot, rotor, column] (4 rotors) and PROT[rotor, column] (8 rotors) --------
R_POS = 0  # position in the body frame (FRD, or P for the pair), m
R_AXIS = 3  # unit thrust direction in the body frame
R_TAU = 6  # torque per newton of thrust in the body frame: pos x axis + k_tau reaction_axis, m
NR = 9

# --- event counters CNT[column] (int64) -----------------------------------------------------------
CNT_STEPS = 0
CNT_LATCHES = 1
CNT_SPLITS = 2
CNT_HARD_LANDINGS = 3
CNT_TOUCHDOWNS = 4
CNT_REJECTED_LATCH = 5  # the top touched the base's face outside tolerance or with PEMs released
NCNT = 8
