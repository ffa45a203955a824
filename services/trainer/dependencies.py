"""What the trainer's routes depend on, as FastAPI dependencies.

`create_app` keeps one `TrainerState` on `app.state.trainer`; the routes ask for its parts
through the `Annotated` aliases below instead of closing over them, so the routers can live
in modules of their own and no object is global.
"""

from __future__ import annotations

import hmac
from collections.abc import Callable
from dataclasses import dataclass
from typing import Annotated

from fastapi import Depends, HTTPException, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer

from shared.distribution import ModelAnnouncer
from shared.registry.store import Registry
from shared.training.runner import JobRunner


@dataclass
class TrainerSettings:
    """The limits and the token, from the command line (services/trainer/main.py)."""

    max_upload_bytes: int = 50 * 2**20
    max_samples: int = 1_000_000
    token: str | None = None

    @property
    def max_upload_mb(self) -> float:
        """`--max-upload-mb`: the largest body in MB (2**20 bytes)."""
        return self.max_upload_bytes / 2**20


@dataclass(frozen=True)
class TrainerState:
    """Everything the routes share, built once by `create_app`."""

    registry: Registry
    runner: JobRunner
    settings: TrainerSettings
    announcer: ModelAnnouncer | None
    bus_ok: Callable[[], bool]


# The getters are `async` because a plain `def` dependency would run in a worker thread:
# a thread hop for an attribute lookup.


async def get_state(request: Request) -> TrainerState:
    return request.app.state.trainer


StateDep = Annotated[TrainerState, Depends(get_state)]


async def get_registry(state: StateDep) -> Registry:
    return state.registry


async def get_runner(state: StateDep) -> JobRunner:
    return state.runner


async def get_settings(state: StateDep) -> TrainerSettings:
    return state.settings


async def get_announcer(state: StateDep) -> ModelAnnouncer | None:
    return state.announcer


RegistryDep = Annotated[Registry, Depends(get_registry)]
RunnerDep = Annotated[JobRunner, Depends(get_runner)]
SettingsDep = Annotated[TrainerSettings, Depends(get_settings)]
AnnouncerDep = Annotated[ModelAnnouncer | None, Depends(get_announcer)]

# auto_error=False: without a well-formed header `authorised` refuses the request itself,
# with its own 401 and message.
Credentials = Annotated[HTTPAuthorizationCredentials | None, Depends(HTTPBearer(auto_error=False))]


async def authorised(settings: SettingsDep, credentials: Credentials) -> None:
    """The bearer token check; `create_app` puts it on the mutating routes when a token is set."""
    given = credentials.credentials if credentials is not None else ""
    token = settings.token  # None never gets here (no guard without a token): refuse, not open
    if token is None or not hmac.compare_digest(given.encode(), token.encode()):
        raise HTTPException(
            401,
            "Authorization: a valid bearer token is required",
            {"WWW-Authenticate": "Bearer"},
        )
