"""The gallery's pages and crops are written in a thread while the report waits for and writes its figures: every
one in place when ``build_report`` returns, and an error of either side still raised (the same bytes however they
were made: ``tests/reporting/test_gallery_elsewhere.py``)."""

from __future__ import annotations

import shutil
import threading
import time

import pytest

from omnibench import storage
from omnibench.errors import StorageError
from omnibench.reporting import report as report_module
from omnibench.reporting.report import build_report


def test_meanwhile_waits_and_raises():
    done: list[str] = []

    def slow(tag: str) -> None:
        time.sleep(0.2)
        done.append(tag)

    with report_module._Meanwhile(slow, "pages"):
        assert done == []
    assert done == ["pages"]

    def broken() -> None:
        raise StorageError("gallery/x.jpg", "disk full")

    with pytest.raises(StorageError, match="disk full"):
        with report_module._Meanwhile(broken):
            pass
    with pytest.raises(KeyError):  # the block's own error goes on, after the thread
        with report_module._Meanwhile(slow, "after an error"):
            raise KeyError("figure")
    assert done[-1] == "after an error"
    started = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):  # an interrupt does not wait for the thread
        with report_module._Meanwhile(time.sleep, 1.0):
            raise KeyboardInterrupt
    assert time.perf_counter() - started < 0.5


def test_the_pages_are_written_beside_the_figures(scene_run, tmp_path, monkeypatch):
    run = tmp_path / "run"
    shutil.copytree(scene_run, run)
    where: dict[str, set[str]] = {"pages": set(), "figures": set()}
    write_many, write_bytes = storage.write_many, storage.write_bytes

    def many(files):
        files = list(files)
        where["pages"].add(threading.current_thread().name)
        return write_many(files)

    def one(path, data):
        if "figures" in str(path):
            where["figures"].add(threading.current_thread().name)
        return write_bytes(path, data)

    monkeypatch.setattr(storage, "write_many", many)
    monkeypatch.setattr(storage, "write_bytes", one)
    build_report(run)
    assert where["pages"] and all(name.startswith("omnibench-pages") for name in where["pages"])
    assert where["figures"] == {threading.main_thread().name}
    pages = sorted(p.relative_to(run) for p in (run / "gallery").rglob("*") if p.is_file())
    assert any(p.suffix == ".html" for p in pages) and any(p.suffix == ".jpg" for p in pages)

    crops = [p for p in pages if p.suffix == ".jpg"]
    linked = "".join((run / p).read_text() for p in pages if p.suffix == ".html")
    assert all(p.name in linked for p in crops)  # every crop written is one a page shows
