"""Defaults of the bus, in a module light enough for `attractor --help` to import."""

DEFAULT_PREFIX = "attractor"
DEFAULT_HUB = "tcp/127.0.0.1:7447"
# Small chunks bound what a crash loses (the rest of the current chunk); the recorder also
# closes a chunk at least every flush interval.
DEFAULT_CHUNK_BYTES = 64 * 1024
DEFAULT_FLUSH_INTERVAL_S = 0.5
