"""``storage.write_many`` writes many small files as ``write_bytes`` would, several at a time."""

from __future__ import annotations

import pytest

from omnibench import storage
from omnibench.errors import StorageError


def test_every_file_is_written_whole_and_the_paths_come_back_in_order(tmp_path):
    files = [(tmp_path / "a" / f"{k}.bin", bytes([k]) * (k + 1)) for k in range(40)]
    assert storage.write_many(files) == [path for path, _ in files]
    for path, data in files:
        assert path.read_bytes() == data
    assert not list(tmp_path.rglob("*.tmp"))  # no temporary file left behind


def test_none_or_one_file(tmp_path):
    assert storage.write_many([]) == []
    assert storage.write_many([(tmp_path / "one", b"x")]) == [tmp_path / "one"]
    assert (tmp_path / "one").read_bytes() == b"x"


def test_a_folder_in_the_way_is_the_error_of_its_file(tmp_path):
    (tmp_path / "b").mkdir()
    with pytest.raises(StorageError) as info:
        storage.write_many([(tmp_path / "a", b"1"), (tmp_path / "b", b"2"), (tmp_path / "c", b"3")])
    assert info.value.where == str(tmp_path / "b")
    assert (tmp_path / "a").read_bytes() == b"1"
