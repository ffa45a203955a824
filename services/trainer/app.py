"""The trainer's REST API: datasets in, jobs run, versions out (logic in shared/)."""

from __future__ import annotations

import hmac
import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import Annotated, Any

from fastapi import Depends, FastAPI, HTTPException, Path, Query, Request, Response
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.openapi.utils import get_openapi
from fastapi.responses import JSONResponse
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from pydantic import BaseModel, ConfigDict, Field, ValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException

from services.trainer.body_limit import BodySizeLimit
from shared.distribution import ModelAnnouncer
from shared.registry.names import NAME_PATTERN, check_alias
from shared.registry.records import (
    AliasInfo,
    DatasetInfo,
    JobInfo,
    JobStatus,
    ModelSummary,
    VersionInfo,
)
from shared.registry.store import ConflictError, NotFoundError, Registry
from shared.training.datasets import (
    DatasetError,
    DatasetIn,
    from_csv,
    from_mcap,
    from_model,
)
from shared.training.request import JobRequest
from shared.training.runner import JobRunner, QueueFullError

log = logging.getLogger("services.trainer")

Name = Annotated[str, Path(pattern=NAME_PATTERN, description="model name")]
AliasName = Annotated[str, Path(pattern=NAME_PATTERN, description="alias, e.g. production")]
Version = Annotated[int, Path(ge=1, le=2**31, description="version number")]
Id = Annotated[str, Path(pattern=r"^[0-9a-f]{16}$")]
Credentials = Annotated[HTTPAuthorizationCredentials | None, Depends(HTTPBearer(auto_error=False))]


@dataclass
class TrainerSettings:
    max_upload_bytes: int = 50 * 2**20
    max_samples: int = 1_000_000
    token: str | None = None

    @property
    def max_upload_mb(self) -> float:
        """`--max-upload-mb`: the largest body in MB (2**20 bytes)."""
        return self.max_upload_bytes / 2**20


class Problem(BaseModel):
    """Every 4xx answer: one line naming the field at fault, and pydantic's details."""

    detail: str
    errors: list[dict[str, Any]] = Field(default_factory=list)


class AliasRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    version: int = Field(ge=1, le=2**31)


class Health(BaseModel):
    status: str


class Readiness(BaseModel):
    ready: bool
    registry: bool
    bus: bool
    workers: bool
    executor: str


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


def _validation_problem(errors: list[dict], prefix: tuple = ()) -> JSONResponse:
    shown = [
        {"loc": [*prefix, *e.get("loc", ())], "msg": e.get("msg", ""), "type": e.get("type", "")}
        for e in errors
    ]
    lines = [f"{_where(e['loc'])}: {e['msg']}" for e in shown[:3]]
    detail = "; ".join(lines) + ("; ..." if len(shown) > 3 else "")
    return JSONResponse(
        status_code=422, content=jsonable_encoder(Problem(detail=detail, errors=shown))
    )


def _problem(loc: tuple, message: str) -> JSONResponse:
    return _validation_problem([{"loc": loc, "msg": message, "type": "value_error"}])


def _text(body: bytes) -> str:
    try:
        return body.decode("utf-8")
    except UnicodeDecodeError as error:
        raise DatasetError("body", f"not UTF-8 text (byte {error.start})") from None


def create_app(
    registry: Registry,
    runner: JobRunner,
    settings: TrainerSettings,
    announcer: ModelAnnouncer | None = None,
    bus_ok: Callable[[], bool] = lambda: False,
) -> FastAPI:
    app = FastAPI(
        title="Attractor trainer",
        version="1",
        description="Fits, versions and publishes stable dynamical systems (Table III).",
    )
    app.add_middleware(BodySizeLimit, max_bytes=settings.max_upload_bytes)

    def authorised(credentials: Credentials) -> None:
        given = credentials.credentials if credentials is not None else ""
        if not hmac.compare_digest(given.encode(), settings.token.encode()):
            raise HTTPException(
                401,
                "Authorization: a valid bearer token is required",
                {"WWW-Authenticate": "Bearer"},
            )

    # Without a token the API is open, and its OpenAPI document declares no security.
    mutating = [Depends(authorised)] if settings.token else []

    @app.exception_handler(RequestValidationError)
    async def _invalid(_request: Request, error: RequestValidationError) -> JSONResponse:
        return _validation_problem(list(error.errors()))

    @app.exception_handler(StarletteHTTPException)
    async def _http(_request: Request, error: StarletteHTTPException) -> JSONResponse:
        return JSONResponse(
            status_code=error.status_code,
            content={"detail": str(error.detail), "errors": []},
            headers=error.headers,
        )

    @app.exception_handler(NotFoundError)
    async def _missing(_request: Request, error: NotFoundError) -> JSONResponse:
        return JSONResponse(status_code=404, content={"detail": str(error), "errors": []})

    @app.exception_handler(ConflictError)
    async def _conflict(_request: Request, error: ConflictError) -> JSONResponse:
        return JSONResponse(status_code=409, content={"detail": str(error), "errors": []})

    @app.exception_handler(QueueFullError)
    async def _full(_request: Request, error: QueueFullError) -> JSONResponse:
        return JSONResponse(
            status_code=429,
            content={"detail": str(error), "errors": []},
            headers={"Retry-After": str(error.retry_after_s)},
        )

    # -- health --------------------------------------------------------------------------

    @app.get("/healthz", response_model=Health)
    async def healthz() -> Health:  # on the event loop itself: no thread hop
        return Health(status="ok")

    @app.get("/readyz", response_model=Readiness, responses={503: {"model": Readiness}})
    def readyz(response: Response) -> Readiness:
        state = Readiness(
            ready=False,
            registry=registry.is_open(),
            bus=bus_ok(),
            workers=runner.alive,
            executor=runner.executor.description,
        )
        state.ready = state.registry and state.bus and state.workers
        if not state.ready:
            response.status_code = 503
        return state

    # -- datasets ------------------------------------------------------------------------

    @app.post(
        "/v1/datasets",
        status_code=201,
        response_model=DatasetInfo,
        responses={**ERRORS, 200: {"model": DatasetInfo, "description": "already stored"}},
        dependencies=mutating,
        openapi_extra={
            "requestBody": {
                "required": True,
                "content": {
                    "application/json": {"schema": {"$ref": "#/components/schemas/DatasetIn"}},
                    "text/csv": {"schema": {"type": "string"}},
                    "application/x-mcap": {"schema": {"type": "string", "format": "binary"}},
                },
            }
        },
    )
    async def upload_dataset(
        request: Request,
        response: Response,
        name: Annotated[
            str | None,
            Query(pattern=NAME_PATTERN, description="the dataset's name, for a CSV or MCAP upload"),
        ] = None,
        robot: Annotated[
            str | None,
            Query(pattern=NAME_PATTERN, description="the taught robot, for an MCAP upload"),
        ] = None,
        target_frame: Annotated[
            str,
            Query(pattern=NAME_PATTERN, description="the target whose frame the demos are in"),
        ] = "target",
    ) -> DatasetInfo | JSONResponse:
        """Demonstrations as JSON (`{name, demos: [{t, x, v?}]}`), as CSV (`?name=`), or as an
        `attractor teach` recording (`application/x-mcap`, `?name=&robot=&target_frame=`)."""
        kind = request.headers.get("content-type", "").split(";")[0].strip().lower()
        if kind not in ("application/json", "text/csv", "application/x-mcap"):
            raise HTTPException(
                415, "content-type: send application/json, text/csv or application/x-mcap"
            )
        body = await request.body()  # BodySizeLimit stops it while reading
        try:
            if kind == "application/json":
                parsed = from_model(DatasetIn.model_validate_json(body), settings.max_samples)
            elif name is None:
                return _problem(("query", "name"), "a CSV or MCAP upload needs ?name=NAME")
            elif kind == "application/x-mcap":
                if robot is None:
                    return _problem(("query", "robot"), "an MCAP upload needs ?robot=ROBOT")
                parsed = from_mcap(name, body, robot, target_frame, settings.max_samples)
            else:
                parsed = from_csv(name, _text(body), settings.max_samples)
        except ValidationError as error:
            return _validation_problem(list(error.errors()), prefix=("body",))
        except DatasetError as error:
            return _problem(tuple(error.field.split(".")), error.message)
        info, created = registry.add_dataset(
            parsed.name,
            parsed.content,
            parsed.content_hash,
            len(parsed.demos),
            parsed.dim,
            parsed.n_samples,
        )
        if created:
            log.info("dataset %s stored (%s, %d demos)", info.id, info.name, info.n_demos)
        else:
            response.status_code = 200
        return info

    @app.get("/v1/datasets", response_model=list[DatasetInfo])
    def list_datasets() -> list[DatasetInfo]:
        return registry.list_datasets()

    @app.get("/v1/datasets/{dataset_id}", response_model=DatasetInfo, responses=ERRORS)
    def get_dataset(dataset_id: Id) -> DatasetInfo:
        return registry.get_dataset(dataset_id)

    # -- jobs ----------------------------------------------------------------------------

    @app.post(
        "/v1/jobs", status_code=202, response_model=JobInfo, responses=ERRORS, dependencies=mutating
    )
    def submit_job(job: JobRequest) -> JobInfo:
        """Fit a model from a dataset; answers at once, poll `GET /v1/jobs/{id}`."""
        dataset = registry.get_dataset(job.dataset_id)
        if job.targets is not None and any(len(t) != dataset.dim for t in job.targets):
            return _validation_problem(
                [
                    {
                        "loc": ("body", "targets"),
                        "msg": f"each target needs {dataset.dim} values (the dataset's dimension)",
                        "type": "value_error",
                    }
                ]
            )
        return runner.submit(
            job.dataset_id, job.model_name, job.fit_options(), job.targets, job.alias, job.plot
        )

    @app.get("/v1/jobs", response_model=list[JobInfo], responses=ERRORS)
    def list_jobs(status: JobStatus | None = None) -> list[JobInfo]:
        return registry.list_jobs(status)

    @app.get("/v1/jobs/{job_id}", response_model=JobInfo, responses=ERRORS)
    def get_job(job_id: Id) -> JobInfo:
        return registry.get_job(job_id)

    @app.delete(
        "/v1/jobs/{job_id}", response_model=JobInfo, responses=ERRORS, dependencies=mutating
    )
    def cancel_job(job_id: Id) -> JobInfo:
        """Cancel a queued or running job (a running fit stops at its next step)."""
        return runner.cancel(job_id)

    # -- models --------------------------------------------------------------------------

    @app.get("/v1/models", response_model=list[ModelSummary])
    def list_models() -> list[ModelSummary]:
        return registry.list_models()

    @app.get("/v1/models/{name}/versions", response_model=list[VersionInfo], responses=ERRORS)
    def list_versions(name: Name) -> list[VersionInfo]:
        return registry.list_versions(name)

    @app.get("/v1/models/{name}/versions/{version}", response_model=VersionInfo, responses=ERRORS)
    def get_version(name: Name, version: Version) -> VersionInfo:
        return registry.get_version(name, version)

    @app.get(
        "/v1/models/{name}/versions/{version}/artifact",
        response_class=Response,
        responses={
            **ERRORS,
            200: {"content": {"application/json": {}}, "description": "model file"},
        },
    )
    def get_artifact(name: Name, version: Version) -> Response:
        """The model file, byte for byte what `attractor fit` writes."""
        return Response(registry.artifact(name, version), media_type="application/json")

    @app.get(
        "/v1/models/{name}/versions/{version}/plot.png",
        response_class=Response,
        responses={**ERRORS, 200: {"content": {"image/png": {}}, "description": "figure"}},
    )
    def get_plot(name: Name, version: Version) -> Response:
        return Response(registry.plot(name, version), media_type="image/png")

    @app.delete(
        "/v1/models/{name}/versions/{version}",
        status_code=204,
        response_class=Response,
        responses=ERRORS,
        dependencies=mutating,
    )
    def delete_version(name: Name, version: Version) -> Response:
        """Refused with 409 while an alias points to the version."""
        registry.delete_version(name, version)
        if announcer is not None:
            announcer.announce(name, version, "deleted")
        return Response(status_code=204)

    @app.put(
        "/v1/models/{name}/aliases/{alias}",
        response_model=AliasInfo,
        responses=ERRORS,
        dependencies=mutating,
    )
    def set_alias(name: Name, alias: AliasName, body: AliasRequest) -> AliasInfo | JSONResponse:
        """Point an alias (e.g. `production`) at a version; announces a ModelEvent."""
        try:
            check_alias(alias)
        except ValueError as error:
            return _problem(("path", "alias"), str(error))
        info = registry.set_alias(name, alias, body.version)
        if announcer is not None:
            data_hash = registry.get_version(name, body.version).data_hash
            announcer.announce(name, body.version, "aliased", alias=alias, data_hash=data_hash)
        return info

    @app.get("/v1/models/{name}/aliases/{alias}", response_model=AliasInfo, responses=ERRORS)
    def get_alias(name: Name, alias: AliasName) -> AliasInfo:
        return registry.get_alias(name, alias)

    @app.get("/v1/models/{name}/aliases", response_model=list[AliasInfo], responses=ERRORS)
    def list_aliases(name: Name) -> list[AliasInfo]:
        registry.list_versions(name)  # 404 for an unknown model
        return registry.list_aliases(name)

    def openapi() -> dict:
        if app.openapi_schema is None:
            schema = get_openapi(
                title=app.title, version=app.version, description=app.description, routes=app.routes
            )
            # The dataset body is read by hand (JSON or CSV): its model is added here.
            components = schema.setdefault("components", {}).setdefault("schemas", {})
            body = DatasetIn.model_json_schema(ref_template="#/components/schemas/{model}")
            components.update(body.pop("$defs", {}))
            components["DatasetIn"] = body
            app.openapi_schema = schema
        return app.openapi_schema

    app.openapi = openapi
    return app
