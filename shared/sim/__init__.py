"""The PyBullet simulation behind the simulator service, usable without a bus.

Scene building, stepping, command validation and application, perturbations and the
lock-step bookkeeping live here; `services/simulator` only wires them to the bus and
keeps time.
"""
