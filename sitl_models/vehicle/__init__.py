"""The PX4-like MAVLink face of each simulated Cobot: modes, commands, parameters, telemetry,
offboard, direct motor commands and the multicopter flight controller (docs/px4_emulation.md)."""
