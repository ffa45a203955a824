"""The bus: message schemas, key expressions, Zenoh sessions, MCAP recording and replay.

Heavy parts (Zenoh, MCAP) load only when their module is imported.
"""
