"""The registry on a full disk and in a read-only folder (real file systems, no mocks):
every write is refused whole with one StorageError naming the folder, nothing stored
changes, and a job's end is kept until the folder takes it."""

from __future__ import annotations

import hashlib

import pytest

from shared.registry.store import Registry, StorageError
from tests.registry.test_registry import META
from tests.support.filesystems import fill, read_only, small_disk


def _stored(registry: Registry) -> dict:
    """Everything a user could read back: the listings and every file's bytes (hashed)."""
    files = {
        str(p.relative_to(registry.data_dir)): hashlib.sha256(p.read_bytes()).hexdigest()
        for folder in ("datasets", "artifacts")
        for p in sorted((registry.data_dir / folder).iterdir())
    }
    return {
        "datasets": registry.list_datasets(),
        "models": registry.list_models(),
        "versions": registry.list_versions("reach"),
        "files": files,
    }


def _some_content(registry: Registry) -> None:
    registry.add_dataset("d", b'{"demos": []}', "0" * 64, 1, 2, 10)
    registry.add_version("reach", b"m1", b"png", META)
    registry.set_alias("reach", "production", 1)
    for job_id in ("a" * 16, "b" * 16):
        registry.add_job(job_id, "0" * 16, "reach", {}, None, None)
    registry.start_job("a" * 16)


def test_a_full_disk_refuses_every_write_and_keeps_job_ends(tmp_path):
    with small_disk(tmp_path / "disk", size_kib=2048) as disk:
        registry = Registry(disk / "data")
        _some_content(registry)
        before = _stored(registry)
        filler = fill(disk)

        refusals = [
            lambda: registry.add_dataset("e", b"x" * 9000, "1" * 64, 1, 2, 10),
            lambda: registry.add_version("reach", b"m2" * 5000, None, META),
            lambda: registry.add_job("c" * 16, "0" * 16, "reach", {}, None, None),
        ]
        for write in refusals:
            with pytest.raises(StorageError) as refused:
                write()
            assert str(refused.value) == (
                f"data folder {disk / 'data'} is not writable: no space left on device"
            )
        # A job's end is kept in memory and shown as if written, not left `running`.
        assert registry.finish_job("a" * 16, "failed", "the model was not stored")
        assert registry.finish_job("b" * 16, "cancelled", "cancelled on request")
        assert not registry.finish_job("a" * 16, "succeeded")  # it has ended already
        assert registry.get_job("a" * 16).status == "failed"
        assert [j.id for j in registry.list_jobs("cancelled")] == ["b" * 16]
        assert registry.count_jobs("queued", "running") == 0
        assert registry.write_unwritten() == 2  # still no room
        assert _stored(registry) == before

        filler.unlink()
        assert registry.write_unwritten() == 0
        registry.close()
        reopened = Registry(disk / "data")
        assert {j.id: j.status for j in reopened.list_jobs()} == {
            "a" * 16: "failed",
            "b" * 16: "cancelled",
        }
        assert reopened.get_job("a" * 16).error == "the model was not stored"
        assert _stored(reopened) == before
        reopened.close()


def test_a_read_only_folder_refuses_new_files_and_changes_nothing(tmp_path):
    registry = Registry(tmp_path / "data")
    _some_content(registry)
    before = _stored(registry)
    with read_only(registry.data_dir):
        for write in (
            lambda: registry.add_dataset("e", b"{}", "1" * 64, 1, 2, 10),
            lambda: registry.add_version("reach", b"m2", None, META),
        ):
            with pytest.raises(StorageError, match="is not writable: (read-only|permission)"):
                write()
        assert _stored(registry) == before
    assert registry.add_version("reach", b"m2", None, META).version == 2  # writable again
    registry.close()


def test_a_restart_on_a_full_disk_names_it_and_loses_nothing(tmp_path):
    with small_disk(tmp_path / "disk", size_kib=2048) as disk:
        registry = Registry(disk / "data")
        _some_content(registry)
        before = _stored(registry)
        registry.close()
        filler = fill(disk)
        # Opening (its WAL file) or marking the job that was running: refused, named.
        with pytest.raises(StorageError, match="is not writable: no space left on device$"):
            Registry(disk / "data").fail_interrupted()
        filler.unlink()
        reopened = Registry(disk / "data")
        assert _stored(reopened) == before
        assert reopened.fail_interrupted() == ["a" * 16]
        reopened.close()
