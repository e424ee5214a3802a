"""The umbrella console script ``shapeshifter``: one subcommand per process or tool (``cli.py``)."""
