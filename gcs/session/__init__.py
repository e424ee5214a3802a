"""One GCS session: the I/O thread, commands with MAVSDK's retries and their results, setpoint
streams, waiting on vehicle time."""
