"""The tracker service: target poses from a scenario or a simulated camera."""
