"""The registry: SQLite (WAL) for metadata, content-addressed files for data and artifacts.

Layout under the data directory:
- `registry.sqlite3` (+ its WAL files): datasets, jobs, model versions, aliases;
- `datasets/{content_hash}.json`: each dataset's demonstrations;
- `artifacts/{sha256}.json` and `.png`: model files and plots.

Files are written first (atomically) and rows after, in one transaction: a crash leaves
at most an unreferenced file, never a row without its file or half a version. Version
rows cannot be updated (a trigger refuses it): a version never changes once written.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import sqlite3
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from shared.registry.errors import ConflictError, NotFoundError, RegistryError
from shared.registry.files import remove_stale_temporaries, write_atomically
from shared.registry.records import (
    FINISHED,
    AliasInfo,
    DatasetInfo,
    JobInfo,
    JobProgress,
    ModelSummary,
    VersionInfo,
)
from shared.registry.storage import StorageError, storage_error

__all__ = ["ConflictError", "NotFoundError", "Registry", "RegistryError", "StorageError"]

log = logging.getLogger(__name__)

SCHEMA = """
CREATE TABLE IF NOT EXISTS datasets (
    id TEXT PRIMARY KEY,
    name TEXT NOT NULL,
    content_hash TEXT NOT NULL UNIQUE,
    n_demos INTEGER NOT NULL,
    dim INTEGER NOT NULL,
    n_samples INTEGER NOT NULL,
    created TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS jobs (
    id TEXT PRIMARY KEY,
    dataset_id TEXT NOT NULL REFERENCES datasets(id),
    model_name TEXT NOT NULL,
    options TEXT NOT NULL,
    targets TEXT,
    alias TEXT,
    plot INTEGER NOT NULL DEFAULT 1,
    status TEXT NOT NULL,
    progress TEXT NOT NULL,
    version INTEGER,
    error TEXT,
    created TEXT NOT NULL,
    started TEXT,
    finished TEXT
);
CREATE TABLE IF NOT EXISTS models (
    name TEXT PRIMARY KEY,
    last_version INTEGER NOT NULL  -- never decreases: a deleted version's number is not reused
);
CREATE TABLE IF NOT EXISTS versions (
    name TEXT NOT NULL REFERENCES models(name),
    version INTEGER NOT NULL,
    meta TEXT NOT NULL,
    artifact_sha256 TEXT NOT NULL,
    plot_sha256 TEXT,
    created TEXT NOT NULL,
    PRIMARY KEY (name, version)
);
CREATE TRIGGER IF NOT EXISTS versions_immutable BEFORE UPDATE ON versions
BEGIN SELECT RAISE(ABORT, 'model versions are immutable'); END;
CREATE TABLE IF NOT EXISTS aliases (
    name TEXT NOT NULL,
    alias TEXT NOT NULL,
    version INTEGER NOT NULL,
    updated TEXT NOT NULL,
    PRIMARY KEY (name, alias),
    FOREIGN KEY (name, version) REFERENCES versions(name, version)
);
"""


def utc_now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


@dataclass(frozen=True)
class JobEnd:
    """How a job ended, while the data folder cannot take it (`Registry.finish_job`)."""

    status: str
    error: str | None
    finished: str


class Registry:
    """One SQLite connection shared by the API's threads, behind a lock.

    A write the data folder cannot take (full, read-only) raises StorageError and changes
    nothing, except a job's end: that is kept in memory, shown by every read and written
    by `write_unwritten` once the folder takes it, so that no job stays `running` because
    the disk is full. A restart before then fails the job as interrupted.
    """

    def __init__(self, data_dir: str | Path) -> None:
        self.data_dir = Path(data_dir)
        self._lock = threading.RLock()
        self._unwritten: dict[str, JobEnd] = {}
        with self._storage_faults():  # a full disk at the start is named too
            for folder in ("datasets", "artifacts"):
                (self.data_dir / folder).mkdir(parents=True, exist_ok=True)
            remove_stale_temporaries(self.data_dir)
            self._db = sqlite3.connect(
                self.data_dir / "registry.sqlite3", check_same_thread=False, isolation_level=None
            )
            self._db.row_factory = sqlite3.Row
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=FULL")  # a committed version survives a power cut
            self._db.execute("PRAGMA foreign_keys=ON")
            self._db.executescript(SCHEMA)

    def close(self) -> None:
        with self._lock:
            self._db.close()

    @contextmanager
    def _storage_faults(self) -> Iterator[None]:
        """A full or read-only data folder as a StorageError naming it; other errors pass."""
        try:
            yield
        except (OSError, sqlite3.OperationalError) as error:
            problem = storage_error(error, self.data_dir)
            if problem is None:
                raise
            raise problem from None

    @contextmanager
    def _transaction(self) -> Iterator[sqlite3.Connection]:
        with self._lock, self._storage_faults():
            self._db.execute("BEGIN IMMEDIATE")
            try:
                yield self._db
                self._db.execute("COMMIT")  # may fail too (a full disk): rolled back below
            except BaseException:
                if self._db.in_transaction:  # SQLite may have rolled back already
                    self._db.execute("ROLLBACK")
                raise

    def _write(self, path: Path, data: bytes) -> None:
        with self._storage_faults():
            write_atomically(path, data)

    def _query(self, sql: str, *args: Any) -> list[sqlite3.Row]:
        with self._lock:
            return self._db.execute(sql, args).fetchall()

    def is_open(self) -> bool:
        try:
            self._query("SELECT 1")
        except sqlite3.Error:
            return False
        return True

    # -- datasets ------------------------------------------------------------------------

    def add_dataset(
        self, name: str, content: bytes, content_hash: str, n_demos: int, dim: int, n_samples: int
    ) -> tuple[DatasetInfo, bool]:
        """Store a dataset (or find it: same content, same dataset); True when new."""
        existing = self._query("SELECT * FROM datasets WHERE content_hash = ?", content_hash)
        if existing:
            return _dataset(existing[0]), False
        self._write(self.data_dir / "datasets" / f"{content_hash}.json", content)
        info = DatasetInfo(
            id=content_hash[:16],
            name=name,
            content_hash=content_hash,
            n_demos=n_demos,
            dim=dim,
            n_samples=n_samples,
            created=utc_now(),
        )
        with self._transaction() as db:
            if db.execute(
                "SELECT 1 FROM datasets WHERE content_hash = ?", (content_hash,)
            ).fetchone():
                return self.get_dataset(info.id), False  # the same upload raced us
            db.execute(
                "INSERT INTO datasets VALUES (?, ?, ?, ?, ?, ?, ?)",
                (info.id, name, content_hash, n_demos, dim, n_samples, info.created),
            )
        return info, True

    def get_dataset(self, dataset_id: str) -> DatasetInfo:
        rows = self._query("SELECT * FROM datasets WHERE id = ?", dataset_id)
        if not rows:
            raise NotFoundError(f"no dataset {dataset_id!r}")
        return _dataset(rows[0])

    def list_datasets(self) -> list[DatasetInfo]:
        return [_dataset(r) for r in self._query("SELECT * FROM datasets ORDER BY created, id")]

    def dataset_content(self, dataset_id: str) -> bytes:
        info = self.get_dataset(dataset_id)
        return (self.data_dir / "datasets" / f"{info.content_hash}.json").read_bytes()

    # -- jobs ----------------------------------------------------------------------------

    def add_job(
        self,
        job_id: str,
        dataset_id: str,
        model_name: str,
        options: dict,
        targets: list[list[float]] | None,
        alias: str | None,
        plot: bool = True,
    ) -> JobInfo:
        self.get_dataset(dataset_id)
        with self._transaction() as db:
            db.execute(
                "INSERT INTO jobs (id, dataset_id, model_name, options, targets, alias, plot,"
                " status, progress, created) VALUES (?, ?, ?, ?, ?, ?, ?, 'queued', ?, ?)",
                (
                    job_id,
                    dataset_id,
                    model_name,
                    json.dumps(options),
                    None if targets is None else json.dumps(targets),
                    alias,
                    int(plot),
                    JobProgress().model_dump_json(),
                    utc_now(),
                ),
            )
        return self.get_job(job_id)

    def get_job(self, job_id: str) -> JobInfo:
        rows = self._query("SELECT * FROM jobs WHERE id = ?", job_id)
        if not rows:
            raise NotFoundError(f"no job {job_id!r}")
        return self._job(rows[0])

    def list_jobs(self, status: str | None = None) -> list[JobInfo]:
        with self._lock:
            if status is None or self._unwritten:  # (an unwritten end changes the status)
                rows = self._query("SELECT * FROM jobs ORDER BY created, rowid")
            else:
                rows = self._query(
                    "SELECT * FROM jobs WHERE status = ? ORDER BY created, rowid", status
                )
            jobs = [self._job(r) for r in rows]
        return [job for job in jobs if status is None or job.status == status]

    def count_jobs(self, *statuses: str) -> int:
        with self._lock:
            if self._unwritten:
                return sum(job.status in statuses for job in self.list_jobs())
            marks = ",".join("?" * len(statuses))
            sql = f"SELECT COUNT(*) FROM jobs WHERE status IN ({marks})"
            return self._query(sql, *statuses)[0][0]

    def start_job(self, job_id: str) -> bool:
        """Mark a queued job running; False when it is no longer queued (cancelled)."""
        if job_id in self._unwritten:
            return False
        with self._transaction() as db:
            cursor = db.execute(
                "UPDATE jobs SET status = 'running', started = ?"
                " WHERE id = ? AND status = 'queued'",
                (utc_now(), job_id),
            )
        return cursor.rowcount == 1

    def set_progress(self, job_id: str, progress: JobProgress) -> None:
        if job_id in self._unwritten:
            return
        with self._transaction() as db:
            db.execute(
                "UPDATE jobs SET progress = ? WHERE id = ? AND status = 'running'",
                (progress.model_dump_json(), job_id),
            )

    def finish_job(self, job_id: str, status: str, error: str | None = None) -> bool:
        """End a job that has not ended yet; False if it already had (say, cancelled).

        When the data folder cannot take the write, the end is kept in memory (see the
        class) and this still returns True."""
        assert status in FINISHED
        end = JobEnd(status, error, utc_now())
        with self._lock:
            if job_id in self._unwritten:
                return False
            try:
                return self._write_end(job_id, end)
            except StorageError as problem:
                if self.get_job(job_id).status not in ("queued", "running"):
                    return False
                self._unwritten[job_id] = end
                log.warning("job %s %s; %s: kept until it can be written", job_id, status, problem)
                return True

    def write_unwritten(self) -> int:
        """Write the job ends kept in memory, as far as the data folder takes them now;
        how many still wait."""
        with self._lock:
            for job_id, end in list(self._unwritten.items()):
                try:
                    self._write_end(job_id, end)
                except StorageError:
                    break
                del self._unwritten[job_id]
                log.info("job %s: its end is written now", job_id)
            return len(self._unwritten)

    def _write_end(self, job_id: str, end: JobEnd) -> bool:
        with self._transaction() as db:
            cursor = db.execute(
                "UPDATE jobs SET status = ?, error = ?, finished = ?"
                " WHERE id = ? AND status IN ('queued', 'running')",
                (end.status, end.error, end.finished, job_id),
            )
        return cursor.rowcount == 1

    def fail_interrupted(self) -> list[str]:
        """On start: jobs that were running when the service died are failed, with why."""
        with self._transaction() as db:
            ids = [r[0] for r in db.execute("SELECT id FROM jobs WHERE status = 'running'")]
            db.execute(
                "UPDATE jobs SET status = 'failed', finished = ?,"
                " error = 'the trainer stopped while this job was running; submit it again'"
                " WHERE status = 'running'",
                (utc_now(),),
            )
        return ids

    # -- versions ------------------------------------------------------------------------

    def add_version(
        self,
        name: str,
        artifact: bytes,
        plot: bytes | None,
        meta: dict,
        job_id: str | None = None,
    ) -> VersionInfo:
        """Store a new version of `name` (the next number); with `job_id`, that job succeeds.

        `meta` holds the VersionInfo fields other than name, version, created, the hashes
        and the aliases.
        """
        artifact_sha = sha256(artifact)
        self._write(self.data_dir / "artifacts" / f"{artifact_sha}.json", artifact)
        plot_sha = None
        if plot is not None:
            plot_sha = sha256(plot)
            self._write(self.data_dir / "artifacts" / f"{plot_sha}.png", plot)
        created = utc_now()
        with self._transaction() as db:
            if job_id is not None:
                status = db.execute("SELECT status FROM jobs WHERE id = ?", (job_id,)).fetchone()
                if status is None or status[0] != "running" or job_id in self._unwritten:
                    raise ConflictError(f"job {job_id} is no longer running")
            db.execute(
                "INSERT INTO models VALUES (?, 1) ON CONFLICT(name)"
                " DO UPDATE SET last_version = last_version + 1",
                (name,),
            )
            version = db.execute(
                "SELECT last_version FROM models WHERE name = ?", (name,)
            ).fetchone()[0]
            db.execute(
                "INSERT INTO versions VALUES (?, ?, ?, ?, ?, ?)",
                (name, version, json.dumps(meta), artifact_sha, plot_sha, created),
            )
            if job_id is not None:
                db.execute(
                    "UPDATE jobs SET status = 'succeeded', version = ?, finished = ? WHERE id = ?",
                    (version, created, job_id),
                )
        return self.get_version(name, version)

    def get_version(self, name: str, version: int) -> VersionInfo:
        rows = self._query("SELECT * FROM versions WHERE name = ? AND version = ?", name, version)
        if not rows:
            raise NotFoundError(f"no version {version} of model {name!r}")
        return self._version(rows[0])

    def list_versions(self, name: str) -> list[VersionInfo]:
        rows = self._query("SELECT * FROM versions WHERE name = ? ORDER BY version", name)
        if not rows and not self._query("SELECT 1 FROM models WHERE name = ?", name):
            raise NotFoundError(f"no model {name!r}")
        return [self._version(r) for r in rows]

    def list_models(self) -> list[ModelSummary]:
        out = []
        for row in self._query("SELECT name FROM models ORDER BY name"):
            name = row[0]
            versions = [
                r[0]
                for r in self._query(
                    "SELECT version FROM versions WHERE name = ? ORDER BY version", name
                )
            ]
            aliases = {a.alias: a.version for a in self.list_aliases(name)}
            out.append(
                ModelSummary(
                    name=name,
                    versions=len(versions),
                    latest=versions[-1] if versions else None,
                    aliases=aliases,
                )
            )
        return out

    def resolve(self, name: str, ref: str) -> int:
        """The version a ref names: a number, an alias, or `latest`."""
        if ref.isdigit():
            return self.get_version(name, int(ref)).version
        if ref == "latest":
            rows = self._query("SELECT MAX(version) FROM versions WHERE name = ?", name)
            if rows[0][0] is None:
                raise NotFoundError(f"model {name!r} has no versions")
            return int(rows[0][0])
        return self.get_alias(name, ref).version

    def artifact(self, name: str, version: int) -> bytes:
        info = self.get_version(name, version)
        return (self.data_dir / "artifacts" / f"{info.artifact_sha256}.json").read_bytes()

    def plot(self, name: str, version: int) -> bytes:
        rows = self._query(
            "SELECT plot_sha256 FROM versions WHERE name = ? AND version = ?", name, version
        )
        if not rows:
            raise NotFoundError(f"no version {version} of model {name!r}")
        if rows[0][0] is None:
            raise NotFoundError(f"version {version} of model {name!r} has no plot")
        return (self.data_dir / "artifacts" / f"{rows[0][0]}.png").read_bytes()

    def delete_version(self, name: str, version: int) -> None:
        """Delete a version no alias points to (ConflictError otherwise)."""
        with self._transaction() as db:
            row = db.execute(
                "SELECT artifact_sha256, plot_sha256 FROM versions WHERE name = ? AND version = ?",
                (name, version),
            ).fetchone()
            if row is None:
                raise NotFoundError(f"no version {version} of model {name!r}")
            aliases = [
                r[0]
                for r in db.execute(
                    "SELECT alias FROM aliases WHERE name = ? AND version = ?", (name, version)
                )
            ]
            if aliases:
                raise ConflictError(
                    f"version {version} of {name!r} is aliased as {', '.join(aliases)};"
                    " move the alias first"
                )
            db.execute("DELETE FROM versions WHERE name = ? AND version = ?", (name, version))
        # The files go after the commit: a crash in between leaves only unreferenced files,
        # and so does a folder that refuses the removal (the version is deleted all the same).
        for sha, suffix in ((row[0], ".json"), (row[1], ".png")):
            if sha is not None and not self._query(
                "SELECT 1 FROM versions WHERE artifact_sha256 = ? OR plot_sha256 = ?", sha, sha
            ):
                with contextlib.suppress(OSError):
                    (self.data_dir / "artifacts" / f"{sha}{suffix}").unlink(missing_ok=True)

    # -- aliases -------------------------------------------------------------------------

    def set_alias(self, name: str, alias: str, version: int) -> AliasInfo:
        with self._transaction() as db:
            if not db.execute(
                "SELECT 1 FROM versions WHERE name = ? AND version = ?", (name, version)
            ).fetchone():
                raise NotFoundError(f"no version {version} of model {name!r}")
            db.execute(
                "INSERT INTO aliases VALUES (?, ?, ?, ?) ON CONFLICT(name, alias)"
                " DO UPDATE SET version = excluded.version, updated = excluded.updated",
                (name, alias, version, utc_now()),
            )
        return self.get_alias(name, alias)

    def get_alias(self, name: str, alias: str) -> AliasInfo:
        rows = self._query("SELECT * FROM aliases WHERE name = ? AND alias = ?", name, alias)
        if not rows:
            raise NotFoundError(f"model {name!r} has no alias {alias!r}")
        return AliasInfo(**dict(rows[0]))

    def list_aliases(self, name: str) -> list[AliasInfo]:
        rows = self._query("SELECT * FROM aliases WHERE name = ? ORDER BY alias", name)
        return [AliasInfo(**dict(r)) for r in rows]

    def _job(self, row: sqlite3.Row) -> JobInfo:
        job = _job(row)
        end = self._unwritten.get(job.id)
        if end is None:
            return job
        return job.model_copy(
            update={"status": end.status, "error": end.error, "finished": end.finished}
        )

    def _version(self, row: sqlite3.Row) -> VersionInfo:
        aliases = [
            r[0]
            for r in self._query(
                "SELECT alias FROM aliases WHERE name = ? AND version = ? ORDER BY alias",
                row["name"],
                row["version"],
            )
        ]
        return VersionInfo(
            name=row["name"],
            version=row["version"],
            created=row["created"],
            artifact_sha256=row["artifact_sha256"],
            aliases=aliases,
            **json.loads(row["meta"]),
        )


def _dataset(row: sqlite3.Row) -> DatasetInfo:
    return DatasetInfo(**dict(row))


def _job(row: sqlite3.Row) -> JobInfo:
    data = dict(row)
    data["options"] = json.loads(data["options"])
    data["targets"] = None if data["targets"] is None else json.loads(data["targets"])
    data["progress"] = JobProgress.model_validate_json(data["progress"])
    data["plot"] = bool(data["plot"])
    return JobInfo(**data)
