"""Defaults of the simulated world, in a module light enough for the CLI to import."""

# Robot i of a simulator (or a controller driving several) sits i * SPACING m along y
# from its catalogue base pose, so that several robots do not collide.
DEFAULT_SPACING = 1.5
