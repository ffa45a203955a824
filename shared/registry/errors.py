"""The registry's refusals; each message says what was refused."""

from __future__ import annotations


class RegistryError(Exception):
    """Base of the registry's refusals."""


class NotFoundError(RegistryError, LookupError):
    pass


class ConflictError(RegistryError):
    pass
