"""The viewer service: the live scene in Meshcat (logic in shared.viewer)."""
