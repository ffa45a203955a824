"""The recorder service: records the whole bus into an MCAP log (logic in shared.bus)."""
