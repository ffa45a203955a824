"""The path parameters the routers share: identifiers, model names, versions and aliases."""

from __future__ import annotations

from typing import Annotated

from fastapi import Path

from shared.registry.names import NAME_PATTERN

Name = Annotated[str, Path(pattern=NAME_PATTERN, description="model name")]
AliasName = Annotated[str, Path(pattern=NAME_PATTERN, description="alias, e.g. production")]
Version = Annotated[int, Path(ge=1, le=2**31, description="version number")]
Id = Annotated[str, Path(pattern=r"^[0-9a-f]{16}$")]
