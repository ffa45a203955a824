"""What the registry holds, as the API returns it: datasets, jobs, versions, aliases."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, Field

JobStatus = Literal["queued", "running", "succeeded", "failed", "cancelled"]
FINISHED: tuple[str, ...] = ("succeeded", "failed", "cancelled")


class DatasetInfo(BaseModel):
    id: str
    name: str
    content_hash: str = Field(description="SHA-256 of the demonstrations (t, x, v)")
    n_demos: int
    dim: int
    n_samples: int
    created: str = Field(description="ISO 8601, UTC")


class Decision(BaseModel):
    """One Table III attempt: an EM fit at K and what the checks decided."""

    k: int
    restart: int
    far_field: bool
    passed: bool
    failure: str | None = None
    converged_fraction: float | None = None
    seconds: float


class JobProgress(BaseModel):
    step: str = Field(default="waiting", description="what the job is doing now")
    worker_pid: int | None = Field(default=None, description="the process fitting it")
    k: int | None = Field(default=None, description="K of the latest attempt")
    decisions: list[Decision] = Field(default_factory=list, description="attempts so far")
    log: list[str] = Field(default_factory=list, description="the fit's progress lines (last 50)")


class JobInfo(BaseModel):
    id: str
    dataset_id: str
    model_name: str
    status: JobStatus
    progress: JobProgress
    options: dict[str, Any] = Field(description="the FitOptions the job fits with")
    targets: list[list[float]] | None = None
    alias: str | None = Field(default=None, description="alias set to the new version")
    plot: bool = Field(default=True, description="whether the job draws the model's figure")
    version: int | None = Field(default=None, description="the version it made, once done")
    error: str | None = None
    created: str
    started: str | None = None
    finished: str | None = None


class VersionInfo(BaseModel):
    name: str
    version: int
    created: str
    passed: bool = Field(description="whether the model passed every Table III check")
    k: int
    dim: int
    options: dict[str, Any]
    stability: list[dict[str, Any]]
    regions: list[dict[str, Any]] = Field(description="region of applicability per attractor")
    metrics: dict[str, Any]
    dataset_id: str
    dataset_hash: str
    data_hash: str = Field(description="the model file's hash of its training data")
    artifact_sha256: str
    code_version: str
    job_id: str | None = None
    aliases: list[str] = Field(default_factory=list)


class AliasInfo(BaseModel):
    name: str
    alias: str
    version: int
    updated: str


class ModelSummary(BaseModel):
    name: str
    versions: int
    latest: int | None
    aliases: dict[str, int]
