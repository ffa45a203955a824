"""The trainer service: a REST API that fits, versions and publishes models (logic in shared)."""
