"""Defaults of the bus and of where its services listen on one machine, in a module light
enough for `attractor --help` to import."""

DEFAULT_PREFIX = "attractor"
DEFAULT_HUB = "tcp/127.0.0.1:7447"
# The target whose pose services publish and follow unless told another: targets/target/pose.
DEFAULT_TARGET = "target"
# A crash loses the current chunk: the recorder closes one at least every flush interval,
# which bounds the loss in time. The writer keeps an index entry of each chunk in memory
# until the file is finished (about 1.4 KB with our 29 topics): at 64 KiB a lock-step
# recording grew the recorder 90 MB an hour, so chunks are MCAP's usual 1 MiB.
DEFAULT_CHUNK_BYTES = 1024 * 1024
DEFAULT_FLUSH_INTERVAL_S = 0.5
# The trainer's HTTP endpoint: where `attractor trainer` binds (this machine only) and where
# `attractor up` starts it and finds it.
DEFAULT_TRAINER_HOST = "127.0.0.1"
DEFAULT_TRAINER_PORT = 8000
