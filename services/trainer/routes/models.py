"""/v1/models: the registry's versions (records, model files, figures) and their aliases."""

from __future__ import annotations

from fastapi import APIRouter, Response
from fastapi.responses import JSONResponse
from pydantic import BaseModel, ConfigDict, Field

from services.trainer.dependencies import AnnouncerDep, RegistryDep
from services.trainer.errors import ERRORS, problem
from services.trainer.routes.params import AliasName, Name, Version
from shared.registry.names import check_alias
from shared.registry.records import AliasInfo, ModelSummary, VersionInfo


class AliasRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    version: int = Field(ge=1, le=2**31)


# Two routers, because the token check is added per router: `create_app` includes `writes`
# with it when a token is set, `reads` always without.
reads = APIRouter()
writes = APIRouter()


@reads.get("/v1/models", response_model=list[ModelSummary])
def list_models(registry: RegistryDep) -> list[ModelSummary]:
    return registry.list_models()


@reads.get("/v1/models/{name}/versions", response_model=list[VersionInfo], responses=ERRORS)
def list_versions(name: Name, registry: RegistryDep) -> list[VersionInfo]:
    return registry.list_versions(name)


@reads.get("/v1/models/{name}/versions/{version}", response_model=VersionInfo, responses=ERRORS)
def get_version(name: Name, version: Version, registry: RegistryDep) -> VersionInfo:
    return registry.get_version(name, version)


@reads.get(
    "/v1/models/{name}/versions/{version}/artifact",
    response_class=Response,
    responses={
        **ERRORS,
        200: {"content": {"application/json": {}}, "description": "model file"},
    },
)
def get_artifact(name: Name, version: Version, registry: RegistryDep) -> Response:
    """The model file, byte for byte what `attractor fit` writes."""
    return Response(registry.artifact(name, version), media_type="application/json")


@reads.get(
    "/v1/models/{name}/versions/{version}/plot.png",
    response_class=Response,
    responses={**ERRORS, 200: {"content": {"image/png": {}}, "description": "figure"}},
)
def get_plot(name: Name, version: Version, registry: RegistryDep) -> Response:
    return Response(registry.plot(name, version), media_type="image/png")


@writes.delete(
    "/v1/models/{name}/versions/{version}",
    status_code=204,
    response_class=Response,
    responses=ERRORS,
)
def delete_version(
    name: Name, version: Version, registry: RegistryDep, announcer: AnnouncerDep
) -> Response:
    """Refused with 409 while an alias points to the version."""
    registry.delete_version(name, version)
    if announcer is not None:
        announcer.announce(name, version, "deleted")
    return Response(status_code=204)


@writes.put("/v1/models/{name}/aliases/{alias}", response_model=AliasInfo, responses=ERRORS)
def set_alias(
    name: Name,
    alias: AliasName,
    body: AliasRequest,
    registry: RegistryDep,
    announcer: AnnouncerDep,
) -> AliasInfo | JSONResponse:
    """Point an alias (e.g. `production`) at a version; announces a ModelEvent."""
    try:
        check_alias(alias)
    except ValueError as error:
        return problem(("path", "alias"), str(error))
    info = registry.set_alias(name, alias, body.version)
    if announcer is not None:
        data_hash = registry.get_version(name, body.version).data_hash
        announcer.announce(name, body.version, "aliased", alias=alias, data_hash=data_hash)
    return info


@reads.get("/v1/models/{name}/aliases/{alias}", response_model=AliasInfo, responses=ERRORS)
def get_alias(name: Name, alias: AliasName, registry: RegistryDep) -> AliasInfo:
    return registry.get_alias(name, alias)


@reads.get("/v1/models/{name}/aliases", response_model=list[AliasInfo], responses=ERRORS)
def list_aliases(name: Name, registry: RegistryDep) -> list[AliasInfo]:
    registry.list_versions(name)  # 404 for an unknown model
    return registry.list_aliases(name)
