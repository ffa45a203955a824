"""/v1/jobs: fits submitted to the job queue, listed, followed and cancelled."""

from __future__ import annotations

from fastapi import APIRouter

from services.trainer.dependencies import RegistryDep, RunnerDep
from services.trainer.errors import ERRORS, validation_problem
from services.trainer.routes.params import Id
from shared.registry.records import JobInfo, JobStatus
from shared.training.request import JobRequest

# Two routers, because the token check is added per router: `create_app` includes `writes`
# with it when a token is set, `reads` always without.
reads = APIRouter()
writes = APIRouter()


@writes.post("/v1/jobs", status_code=202, response_model=JobInfo, responses=ERRORS)
def submit_job(job: JobRequest, registry: RegistryDep, runner: RunnerDep) -> JobInfo:
    """Fit a model from a dataset; answers at once, poll `GET /v1/jobs/{id}`."""
    dataset = registry.get_dataset(job.dataset_id)
    if job.targets is not None and any(len(t) != dataset.dim for t in job.targets):
        return validation_problem(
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


@reads.get("/v1/jobs", response_model=list[JobInfo], responses=ERRORS)
def list_jobs(registry: RegistryDep, status: JobStatus | None = None) -> list[JobInfo]:
    return registry.list_jobs(status)


@reads.get("/v1/jobs/{job_id}", response_model=JobInfo, responses=ERRORS)
def get_job(job_id: Id, registry: RegistryDep) -> JobInfo:
    return registry.get_job(job_id)


@writes.delete("/v1/jobs/{job_id}", response_model=JobInfo, responses=ERRORS)
def cancel_job(job_id: Id, runner: RunnerDep) -> JobInfo:
    """Cancel a queued or running job (a running fit stops at its next step)."""
    return runner.cancel(job_id)
