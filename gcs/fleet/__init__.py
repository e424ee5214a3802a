"""The pure picture of every system the GCS hears: tracks, what telemetry says, events, names,
and the analytic energy estimate beside the measurement."""
