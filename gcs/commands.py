"""Operator commands, one table for the console, mission files and the demo.

Each command follows PX4/MAVSDK conventions (COMMAND_LONG with retries, waiting for COMMAND_ACK):

========  =============================================================================================
arm       MAV_CMD_COMPONENT_ARM_DISARM 1                        (disarm: 0, ``force`` = 21196)
takeoff   MAV_CMD_NAV_TAKEOFF, param7 = home AMSL + ``alt_m`` (NaN: PX4's MIS_TAKEOFF_ALT)
goto      SET_POSITION_TARGET_LOCAL_NED position stream (20 Hz, world NED about the Home-base, turned
          into the vehicle's local frame), pre-streamed, then MAV_CMD_DO_SET_MODE OFFBOARD
velocity  the same with a velocity setpoint (NED, m/s) and a yaw rate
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
========  =============================================================================================
"""

from __future__ import annotations

from . import cobot_commands, pair_commands
from .command_table import COMMANDS, OperatorCommand, Param, UsageError, bind, execute

__all__ = [
    "COMMANDS",
    "OperatorCommand",
    "Param",
    "UsageError",
    "bind",
    "cobot_commands",
    "execute",
    "pair_commands",
]
