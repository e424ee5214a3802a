"""The multicopter flight controller of a simulated Cobot, as PX4 runs it: position, attitude and
rate loops, mixer, take-off, auto reference, land detector (``cascade.py`` ties them)."""
