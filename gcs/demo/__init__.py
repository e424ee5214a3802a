"""``shapeshifter demo``: the full simulated Titan mission (``run.py``), its child processes, phases,
meter, energy figures and report."""
