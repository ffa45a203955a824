"""The registry on its own: numbering, immutability, aliases, recovery, atomic files."""

from __future__ import annotations

import sqlite3

import pytest

from shared.registry.files import write_atomically
from shared.registry.store import ConflictError, NotFoundError, Registry, sha256

META = {
    "passed": True,
    "k": 3,
    "dim": 2,
    "options": {},
    "stability": [],
    "regions": [],
    "metrics": {},
    "dataset_id": "0" * 16,
    "dataset_hash": "0" * 64,
    "data_hash": "ab",
    "code_version": "test",
}


@pytest.fixture
def registry(tmp_path):
    store = Registry(tmp_path / "data")
    yield store
    store.close()


def _job(registry: Registry, job_id: str = "j1") -> str:
    registry.add_dataset("d", b'{"demos": []}', "0" * 64, 1, 2, 10)
    registry.add_job(job_id, "0" * 16, "reach", {}, None, None)
    return job_id


def test_versions_number_per_name_and_never_change(registry):
    assert registry.add_version("reach", b"m1", None, META).version == 1
    assert registry.add_version("reach", b"m2", b"png", META).version == 2
    assert registry.add_version("other", b"m3", None, META).version == 1
    assert registry.artifact("reach", 2) == b"m2" and registry.plot("reach", 2) == b"png"
    with pytest.raises(sqlite3.IntegrityError, match="immutable"):
        registry._db.execute("UPDATE versions SET meta = '{}' WHERE name = 'reach'")
    assert registry.resolve("reach", "latest") == 2 and registry.resolve("reach", "1") == 1


def test_aliases_guard_deletion_and_numbers_are_not_reused(registry):
    for data in (b"m1", b"m2"):
        registry.add_version("reach", data, None, META)
    registry.set_alias("reach", "production", 1)
    assert registry.get_version("reach", 1).aliases == ["production"]
    with pytest.raises(ConflictError, match="aliased as production"):
        registry.delete_version("reach", 1)
    registry.set_alias("reach", "production", 2)
    registry.delete_version("reach", 1)
    with pytest.raises(NotFoundError):
        registry.artifact("reach", 1)
    assert not (registry.data_dir / "artifacts" / f"{sha256(b'm1')}.json").exists()
    assert registry.add_version("reach", b"m3", None, META).version == 3
    assert registry.resolve("reach", "production") == 2


def test_same_content_is_the_same_dataset(registry):
    first, created = registry.add_dataset("a", b"{}", "f" * 64, 1, 2, 10)
    again, created_again = registry.add_dataset("b", b"{}", "f" * 64, 1, 2, 10)
    assert created and not created_again and again == first


def test_a_job_that_was_running_fails_on_restart(registry, tmp_path):
    job_id = _job(registry)
    registry.start_job(job_id)
    registry.close()
    reopened = Registry(tmp_path / "data")
    assert reopened.fail_interrupted() == [job_id]
    job = reopened.get_job(job_id)
    assert job.status == "failed" and "stopped while this job was running" in job.error
    reopened.close()


def test_a_cancelled_jobs_model_is_not_stored(registry):
    job_id = _job(registry)
    registry.start_job(job_id)
    registry.finish_job(job_id, "cancelled", "cancelled on request")
    with pytest.raises(ConflictError):
        registry.add_version("reach", b"late", None, META, job_id=job_id)
    with pytest.raises(NotFoundError):
        registry.list_versions("reach")  # the transaction left nothing behind


def test_atomic_write_leaves_no_temporary_and_stale_ones_are_removed(tmp_path):
    target = tmp_path / "data" / "artifacts" / "x.json"
    write_atomically(target, b"one")
    write_atomically(target, b"two")
    assert target.read_bytes() == b"two"
    assert [p.name for p in target.parent.iterdir()] == ["x.json"]
    (target.parent / ".y.json.123.tmp").write_bytes(b"half")  # what a crash leaves
    Registry(tmp_path / "data").close()
    assert sorted(p.name for p in target.parent.iterdir()) == ["x.json"]
