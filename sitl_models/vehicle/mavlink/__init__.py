"""The MAVLink face of a simulated Cobot: the link, message rates, telemetry, the parameter
protocol, commands, offboard setpoints, direct motor commands."""
