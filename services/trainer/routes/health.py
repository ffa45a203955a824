"""GET /healthz (the process answers) and GET /readyz (the registry, bus and workers are up)."""

from __future__ import annotations

from fastapi import APIRouter, Response
from pydantic import BaseModel

from services.trainer.dependencies import StateDep


class Health(BaseModel):
    status: str


class Readiness(BaseModel):
    ready: bool
    registry: bool
    bus: bool
    workers: bool
    executor: str


router = APIRouter()


@router.get("/healthz", response_model=Health)
async def healthz() -> Health:  # on the event loop itself: no thread hop
    return Health(status="ok")


@router.get("/readyz", response_model=Readiness, responses={503: {"model": Readiness}})
def readyz(response: Response, trainer: StateDep) -> Readiness:
    state = Readiness(
        ready=False,
        registry=trainer.registry.is_open(),
        bus=trainer.bus_ok(),
        workers=trainer.runner.alive,
        executor=trainer.runner.executor.description,
    )
    state.ready = state.registry and state.bus and state.workers
    if not state.ready:
        response.status_code = 503
    return state
