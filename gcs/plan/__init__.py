"""QGroundControl plans: the ``.plan`` file (``plan_file``) and its items as MAVLink mission items."""
