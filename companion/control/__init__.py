"""The rolling control law, pure (no sockets, no clock): the allocation M, the rate PI, the roll
supervisor, the rest gyro bias and the safety checks."""
