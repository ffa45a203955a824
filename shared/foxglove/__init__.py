"""Foxglove-native recordings: its schemas, the robots' frames and scenes, service logs."""
