"""The controller service: the 50 Hz GMR + IK loop of Table V (logic in shared.control)."""
