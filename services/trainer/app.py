"""The trainer's REST API: datasets in, jobs run, versions out (logic in shared/).

`create_app` only assembles: the shared objects on `app.state`, the body limit, the Problem
handlers and the routers of `services.trainer.routes`, one module per resource.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any

from fastapi import Depends, FastAPI
from fastapi.openapi.utils import get_openapi

from services.trainer.body_limit import BodySizeLimit
from services.trainer.dependencies import TrainerSettings, TrainerState, authorised
from services.trainer.errors import add_exception_handlers
from services.trainer.routes import datasets, health, jobs, models
from shared.distribution import ModelAnnouncer
from shared.registry.store import Registry
from shared.training.runner import JobRunner

__all__ = ["TrainerSettings", "create_app"]


def create_app(
    registry: Registry,
    runner: JobRunner,
    settings: TrainerSettings,
    announcer: ModelAnnouncer | None = None,
    bus_ok: Callable[[], bool] = lambda: False,
) -> FastAPI:
    """The trainer's app over these objects, kept on `app.state` (nothing module-global)."""
    app = FastAPI(
        title="Attractor trainer",
        version="1",
        description="Fits, versions and publishes stable dynamical systems (Table III).",
    )
    app.state.trainer = TrainerState(registry, runner, settings, announcer, bus_ok)
    # A middleware, not a dependency: it must refuse a body before FastAPI reads it, on
    # every path.
    app.add_middleware(BodySizeLimit, max_bytes=settings.max_upload_bytes)
    add_exception_handlers(app)
    # Without a token the API is open, and its OpenAPI document declares no security.
    guard = [Depends(authorised)] if settings.token else []
    app.include_router(health.router)
    for resource in (datasets, jobs, models):
        app.include_router(resource.writes, dependencies=guard)
        app.include_router(resource.reads)
    app.openapi = partial(_openapi, app)
    return app


def _openapi(app: FastAPI) -> dict[str, Any]:
    """FastAPI's document, made once, with the dataset upload's body model added."""
    if app.openapi_schema is None:
        schema = get_openapi(
            title=app.title, version=app.version, description=app.description, routes=app.routes
        )
        datasets.document_body(schema)
        app.openapi_schema = schema
    return app.openapi_schema
