"""``storage.write_many`` by batches synced together: every file whole or absent, in order, with ``write_bytes``'s
mode, and no temporary file left whatever fails."""

from __future__ import annotations

import os

import pytest

from omnibench import storage
from omnibench.errors import StorageError


def test_files_over_several_batches_are_written_whole_with_the_mode_of_write_bytes(tmp_path, monkeypatch):
    monkeypatch.setattr(storage, "WRITE_BATCH", 7)
    files = [(tmp_path / f"d{k % 3}" / f"{k}.jpg", os.urandom(k * 97 % 5000)) for k in range(30)]
    assert storage.write_many(files) == [path for path, _ in files]
    assert all(path.read_bytes() == data for path, data in files)
    single = storage.write_bytes(tmp_path / "single", b"x")
    assert {p.stat().st_mode for p, _ in files} == {single.stat().st_mode}
    assert not list(tmp_path.rglob("*.tmp"))


def test_a_failure_in_a_later_batch_keeps_the_files_before_it_and_leaves_out_the_rest(tmp_path, monkeypatch):
    monkeypatch.setattr(storage, "WRITE_BATCH", 4)
    files = [(tmp_path / f"{k}.bin", bytes([k])) for k in range(10)]
    (tmp_path / "6.bin").mkdir()
    with pytest.raises(StorageError) as info:
        storage.write_many(files)
    assert info.value.where == str(tmp_path / "6.bin")
    assert [(tmp_path / f"{k}.bin").is_file() for k in range(10)] == [True] * 6 + [False] * 4
    assert not list(tmp_path.rglob("*.tmp"))


def test_a_file_the_disk_does_not_confirm_is_the_error_and_nothing_after_it_is_moved_in(tmp_path, monkeypatch):
    files = [(tmp_path / f"{k}.bin", bytes([k]) * 10) for k in range(12)]
    real_fsync, failing = os.fsync, {}

    def fsync(fd: int) -> None:
        if os.readlink(f"/proc/self/fd/{fd}").split("/")[-1].startswith(".5.bin."):
            failing["fd"] = fd
            raise OSError(5, "Input/output error")
        real_fsync(fd)

    if not os.path.isdir("/proc/self/fd"):
        pytest.skip("needs /proc to name a descriptor's file")
    monkeypatch.setattr(os, "fsync", fsync)
    with pytest.raises(StorageError) as info:
        storage.write_many(files)
    assert "fd" in failing and info.value.where == str(tmp_path / "5.bin")
    assert [(tmp_path / f"{k}.bin").exists() for k in range(12)] == [True] * 5 + [False] * 7
    assert not list(tmp_path.rglob("*.tmp"))
