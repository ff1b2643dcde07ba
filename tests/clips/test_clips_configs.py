"""The real-clip configs and manifests validate (no data needed: manifests are only opened by a run)."""

from __future__ import annotations

from pathlib import Path

import pytest

from omnibench.clips.loader import load_manifest
from omnibench.config import load_config
from omnibench.errors import OmnibenchError

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(("name", "classes"), [("cdnet_highway", ["vehicle"]), ("mot360_demo", ["pedestrian"])])
def test_config_validates_and_points_at_its_manifest(name, classes):
    loaded = load_config(ROOT / "configs" / f"{name}.yaml")
    (clip,) = loaded.config.clips
    assert loaded.resolve_path(clip.manifest).resolve() == ROOT / "annotations" / f"{name}.yaml"
    assert [d.name for d in loaded.config.detectors] == ["proposed", "mog2"]
    assert loaded.config.evaluation.classes == classes


def test_manifests_state_projection_exhaustiveness_and_class_map(monkeypatch, tmp_path):
    monkeypatch.setenv("OMNIBENCH_DATA", str(tmp_path))
    for name in ("cdnet_highway", "mot360_demo"):
        (tmp_path / name).mkdir()
    cdnet, _ = load_manifest(ROOT / "annotations" / "cdnet_highway.yaml")
    mot, data = load_manifest(ROOT / "annotations" / "mot360_demo.yaml")
    assert (cdnet.format, cdnet.projection, cdnet.exhaustive, cdnet.class_map) == ("cdnet", "perspective", True,
                                                                                  {"255": "vehicle"})
    assert (mot.format, mot.projection, mot.exhaustive, mot.frame_size) == ("mot", "equirect", False, [1280, 720])
    assert mot.class_map == {"1": "pedestrian"} and data == tmp_path / "mot360_demo"
    assert cdnet.camera == {} and mot.camera == {}  # heights unknown: distances stay unknown


def test_manifest_with_missing_data_names_the_source(monkeypatch, tmp_path):
    monkeypatch.setenv("OMNIBENCH_DATA", str(tmp_path))
    with pytest.raises(OmnibenchError, match="data not found at .*cdnet_highway .*changedetection.net"):
        load_manifest(ROOT / "annotations" / "cdnet_highway.yaml")
