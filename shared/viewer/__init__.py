"""The viewer's logic: robot geometry from URDFs, the learned field, trails, status, Meshcat.

Everything here runs without a bus; `services/viewer` wires it to one.
"""
