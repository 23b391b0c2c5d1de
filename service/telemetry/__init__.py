"""Telemetry: the service's Zenoh publisher, and the shore tools (recorder, monitor, plots, MCAP recovery)."""
