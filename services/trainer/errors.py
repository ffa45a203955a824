"""The trainer's one shape for every refusal: `Problem` JSON, and the handlers that give it."""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, Field
from starlette.exceptions import HTTPException as StarletteHTTPException

from shared.registry.store import ConflictError, NotFoundError, StorageError
from shared.training.runner import QueueFullError


class Problem(BaseModel):
    """Every 4xx answer: one line naming the field at fault, and pydantic's details."""

    detail: str
    errors: list[dict[str, Any]] = Field(default_factory=list)


# The refusals a route may answer with, for its OpenAPI `responses`.
ERRORS = {
    400: {"model": Problem},
    401: {"model": Problem},
    404: {"model": Problem},
    409: {"model": Problem},
    413: {"model": Problem},
    415: {"model": Problem},
    422: {"model": Problem},
    429: {"model": Problem},
}


def _where(loc: tuple | list) -> str:
    return ".".join(str(part) for part in loc) or "body"


def validation_problem(errors: list[dict], prefix: tuple = ()) -> JSONResponse:
    """A 422 of pydantic-style errors, the first three named in `detail`."""
    shown = [
        {"loc": [*prefix, *e.get("loc", ())], "msg": e.get("msg", ""), "type": e.get("type", "")}
        for e in errors
    ]
    lines = [f"{_where(e['loc'])}: {e['msg']}" for e in shown[:3]]
    detail = "; ".join(lines) + ("; ..." if len(shown) > 3 else "")
    return JSONResponse(
        status_code=422, content=jsonable_encoder(Problem(detail=detail, errors=shown))
    )


def problem(loc: tuple, message: str) -> JSONResponse:
    """A 422 for one field that the route itself found at fault."""
    return validation_problem([{"loc": loc, "msg": message, "type": "value_error"}])


async def _invalid(_request: Request, error: RequestValidationError) -> JSONResponse:
    return validation_problem(list(error.errors()))


async def _http(_request: Request, error: StarletteHTTPException) -> JSONResponse:
    return JSONResponse(
        status_code=error.status_code,
        content={"detail": str(error.detail), "errors": []},
        headers=error.headers,
    )


async def _missing(_request: Request, error: NotFoundError) -> JSONResponse:
    return JSONResponse(status_code=404, content={"detail": str(error), "errors": []})


async def _conflict(_request: Request, error: ConflictError) -> JSONResponse:
    return JSONResponse(status_code=409, content={"detail": str(error), "errors": []})


async def _unwritable(_request: Request, error: StorageError) -> JSONResponse:
    # 409, not a 5xx: the request was understood and refused whole; the data folder's state
    # (full, read-only) is what conflicts with it, and the detail names the folder.
    detail = f"{error}; nothing was changed"
    return JSONResponse(status_code=409, content={"detail": detail, "errors": []})


async def _full(_request: Request, error: QueueFullError) -> JSONResponse:
    return JSONResponse(
        status_code=429,
        content={"detail": str(error), "errors": []},
        headers={"Retry-After": str(error.retry_after_s)},
    )


def add_exception_handlers(app: FastAPI) -> None:
    """Answer FastAPI's own refusals and the registry's and runner's errors as `Problem`s."""
    app.add_exception_handler(RequestValidationError, _invalid)
    app.add_exception_handler(StarletteHTTPException, _http)
    app.add_exception_handler(NotFoundError, _missing)
    app.add_exception_handler(ConflictError, _conflict)
    app.add_exception_handler(StorageError, _unwritable)
    app.add_exception_handler(QueueFullError, _full)
