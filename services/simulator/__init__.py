"""The simulator service: PyBullet on the bus (see shared/sim for the logic)."""
