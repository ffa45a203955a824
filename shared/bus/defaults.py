"""Defaults of the bus and of where its services listen on one machine, in a module light
enough for `attractor --help` to import."""

DEFAULT_PREFIX = "attractor"
DEFAULT_HUB = "tcp/127.0.0.1:7447"
# The target whose pose services publish and follow unless told another: targets/target/pose.
DEFAULT_TARGET = "target"
# Small chunks bound what a crash loses (the rest of the current chunk); the recorder also
# closes a chunk at least every flush interval.
DEFAULT_CHUNK_BYTES = 64 * 1024
DEFAULT_FLUSH_INTERVAL_S = 0.5
# The trainer's HTTP endpoint: where `attractor trainer` binds (this machine only) and where
# `attractor up` starts it and finds it.
DEFAULT_TRAINER_HOST = "127.0.0.1"
DEFAULT_TRAINER_PORT = 8000
