"""Operator commands, one table for the console, mission files and the demo.

Each command follows PX4/MAVSDK conventions (COMMAND_LONG with retries, waiting for COMMAND_ACK):

========  =============================================================================================
arm       MAV_CMD_COMPONENT_ARM_DISARM 1                        (disarm: 0, ``force`` = 21196)
takeoff   MAV_CMD_NAV_TAKEOFF, param7 = home AMSL + ``alt_m`` (NaN: PX4's MIS_TAKEOFF_ALT)
goto      MAV_CMD_DO_REPOSITION (COMMAND_INT, MAV_FRAME_GLOBAL: the world NED point about the
          Home-base as lat/lon/AMSL through the world origin; flag CHANGE_MODE: PX4 flies it in Hold)
orbit     MAV_CMD_DO_ORBIT (COMMAND_INT, MAV_FRAME_GLOBAL: radius, speed, yaw behaviour, the centre's
          lat/lon from world N/E or given, AMSL altitude; PX4 flies it in POSCTL.ORBIT)
velocity  SET_POSITION_TARGET_LOCAL_NED velocity stream (20 Hz, NED m/s and a yaw rate),
          pre-streamed, then MAV_CMD_DO_SET_MODE OFFBOARD (asked every time)
hold      stop the stream, MAV_CMD_DO_SET_MODE AUTO.LOITER      (``stop N`` is the same)
land      stop the stream, MAV_CMD_NAV_LAND
return    stop the stream, MAV_CMD_NAV_RETURN_TO_LAUNCH
mode      MAV_CMD_DO_SET_MODE with PX4's custom main/sub mode
dock      companion: MAV_CMD_SHAPESHIFTER_SET_CONFIGURATION DOCKED (base, top, IMU sysids)
roll      ``rate W``: SHAPESHIFTER_ROLL_SETPOINT stream (10 Hz, y_P = W) after SET_CONFIGURATION
          ROLLING; ``distance D [R]``: MAV_CMD_SHAPESHIFTER_ROLL_DISTANCE (companion stops at D)
stop      no target: stop rolling (zero-rate setpoints, SET_CONFIGURATION DOCKED); ``stop N``: hold N
undock    companion: SET_CONFIGURATION SINGLE_FLIGHT (the companion goes through UNDOCKING)
pem       MAV_CMD_SHAPESHIFTER_PEM (engage 1 / release 0) to one Cobot
prepare   MAV_CMD_SHAPESHIFTER_DOCK_PREPARE (1: docking pose, 0: on its feet) to one Cobot
plan      ``upload FILE [N]``, ``download [N] [FILE]``, ``clear [N]``: a QGroundControl .plan's
          mission, fence and rally items through the mission protocol (mission_protocol.py)
mission   ``start [N]``: MAV_CMD_DO_SET_MODE AUTO.MISSION; ``pause [N]``: AUTO.LOITER
route     ``N E [crr] [terrain] [slope_deg] [max_time_s]``: roll or fly to N,E (gcs/planner) on the
          learnt C_rr, replanned as the companion learns more (nothing is sent)
========  =============================================================================================
"""

from __future__ import annotations

from . import cobot_commands, pair_commands, plan_commands, route_commands
from .table import COMMANDS, OperatorCommand, Param, UsageError, bind, execute

__all__ = [
    "COMMANDS",
    "OperatorCommand",
    "Param",
    "UsageError",
    "bind",
    "cobot_commands",
    "execute",
    "pair_commands",
    "plan_commands",
    "route_commands",
]
