"""What crosses a process boundary: MAVLink state and commands, the Zenoh key space, telemetry records."""
