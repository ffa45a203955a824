"""Targets for the tracker: scripted scenarios (static, shifts, line, circle, random
walk) and a simulated camera that finds a coloured ball. No bus here."""
