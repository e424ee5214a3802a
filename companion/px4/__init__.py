"""The PX4 side of each Cobot: what the companion knows of it (``vehicle_view``), the frames it sends
(``messages``), offboard setpoint streams and COMMAND_LONG retries."""
