"""The model registry: SQLite metadata (WAL) and content-addressed artifacts on disk.

Versions number 1, 2, ... per model name and never change once written; every write is
atomic (files by temporary file, fsync and rename; metadata in one transaction).
"""
