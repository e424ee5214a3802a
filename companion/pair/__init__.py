"""The docked pair: its state machine, the docking/undocking procedures and the controller that runs
them, the rolling loop and the operator's requests."""
