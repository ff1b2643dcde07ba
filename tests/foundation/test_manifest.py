"""Manifest round trip and atomic storage."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from omnibench import storage
from omnibench.manifest import Manifest


def test_manifest_round_trip(tmp_path):
    m = Manifest.new({"clips": [{"synthetic": "sunny"}]}, "ab" * 32, "configs/x.yaml")
    m.finished_utc = "2026-01-01T00:00:00Z"
    m.status = "finished"
    m.save(tmp_path)
    back = Manifest.load(tmp_path)
    assert back == m
    assert back.cpu_count >= 1 and back.cpu_model
    assert "numpy" in back.packages and back.started_utc.endswith("Z")


def test_atomic_write_leaves_no_partial_file(tmp_path):
    target = tmp_path / "out.json"
    storage.write_json(target, {"a": 1})

    def boom(_path):
        _path.write_text("partial")
        raise RuntimeError("killed")

    with pytest.raises(RuntimeError):
        storage.atomic_write(target, boom)
    assert json.loads(target.read_text()) == {"a": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


def test_parquet_and_json_nan(tmp_path):
    df = pd.DataFrame({"a": [1, 2], "b": [0.5, float("nan")]})
    storage.write_parquet(tmp_path / "t.parquet", df)
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "t.parquet"), df)
    storage.write_json(tmp_path / "n.json", {"x": float("nan")})
    assert json.loads((tmp_path / "n.json").read_text()) == {"x": None}
