"""/v1/datasets: demonstrations uploaded (JSON, CSV or an MCAP recording), listed, looked up."""

from __future__ import annotations

import logging
from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Query, Request, Response
from fastapi.responses import JSONResponse
from pydantic import ValidationError

from services.trainer.dependencies import RegistryDep, SettingsDep
from services.trainer.errors import ERRORS, problem, validation_problem
from services.trainer.routes.params import Id
from shared.registry.names import NAME_PATTERN
from shared.registry.records import DatasetInfo
from shared.training.datasets import DatasetError, DatasetIn, from_csv, from_mcap, from_model

log = logging.getLogger("services.trainer")

# Two routers, because the token check is added per router: `create_app` includes `writes`
# with it when a token is set, `reads` always without.
reads = APIRouter()
writes = APIRouter()


def _text(body: bytes) -> str:
    try:
        return body.decode("utf-8")
    except UnicodeDecodeError as error:
        raise DatasetError("body", f"not UTF-8 text (byte {error.start})") from None


@writes.post(
    "/v1/datasets",
    status_code=201,
    response_model=DatasetInfo,
    responses={**ERRORS, 200: {"model": DatasetInfo, "description": "already stored"}},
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
    registry: RegistryDep,
    settings: SettingsDep,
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
            return problem(("query", "name"), "a CSV or MCAP upload needs ?name=NAME")
        elif kind == "application/x-mcap":
            if robot is None:
                return problem(("query", "robot"), "an MCAP upload needs ?robot=ROBOT")
            parsed = from_mcap(name, body, robot, target_frame, settings.max_samples)
        else:
            parsed = from_csv(name, _text(body), settings.max_samples)
    except ValidationError as error:
        return validation_problem(list(error.errors()), prefix=("body",))
    except DatasetError as error:
        return problem(tuple(error.field.split(".")), error.message)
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


@reads.get("/v1/datasets", response_model=list[DatasetInfo])
def list_datasets(registry: RegistryDep) -> list[DatasetInfo]:
    return registry.list_datasets()


@reads.get("/v1/datasets/{dataset_id}", response_model=DatasetInfo, responses=ERRORS)
def get_dataset(dataset_id: Id, registry: RegistryDep) -> DatasetInfo:
    return registry.get_dataset(dataset_id)


def document_body(schema: dict[str, Any]) -> None:
    """Add the JSON upload's model to an OpenAPI document: `upload_dataset` reads its body by
    hand (JSON, CSV or MCAP), so FastAPI does not know it."""
    components = schema.setdefault("components", {}).setdefault("schemas", {})
    body = DatasetIn.model_json_schema(ref_template="#/components/schemas/{model}")
    components.update(body.pop("$defs", {}))
    components["DatasetIn"] = body
