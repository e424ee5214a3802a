"""Operator commands (one table for the console, mission files and the demo), the console,
conditions and mission files."""
