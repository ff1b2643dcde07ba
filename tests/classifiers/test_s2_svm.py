"""Known answers of [S2]'s SVM classifier: separable sets, shuffled labels, the model file, the blob features."""

from __future__ import annotations

import json

import numpy as np
import pytest

from omnibench import registry
from omnibench.camera.seam import Box
from omnibench.classifiers.classified import ClassifiedDetector
from omnibench.classifiers.features import FEATURE_NAMES, blob_features
from omnibench.classifiers.model_file import load_model, save_model
from omnibench.classifiers.svm import train_svm
from omnibench.detectors.base import Detection, DetectorOutput
from omnibench.errors import OmnibenchError


def _separable(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    vehicle = rng.random(n) < 0.4
    x = rng.normal(size=(n, 4))
    x[:, 0] = np.where(vehicle, 2.0, -2.0) * (1.0 + rng.random(n))  # vehicles are large blobs: a gap of 4 on x0
    return x.astype(np.float32), vehicle


def test_a_separable_set_is_classified_perfectly() -> None:
    x, y = _separable(200, 0)
    model = registry.classifiers.create("s2_svm").fit(x, y)
    xt, yt = _separable(200, 1)
    assert np.array_equal(model.is_vehicle(xt), yt)
    linear = train_svm(x, y, kernel="linear")
    assert np.array_equal(linear.is_vehicle(xt), yt)


def test_shuffled_labels_score_near_chance() -> None:
    x, y = _separable(400, 2)
    rng = np.random.default_rng(3)
    shuffled = rng.permutation(y)  # the labels no longer say anything about the features
    model = train_svm(x, shuffled)
    assert (model.is_vehicle(x) == shuffled).mean() > 0.5  # it fits its own noise a little
    xt, yt = _separable(4000, 4)
    yt = rng.permutation(yt)
    called = model.is_vehicle(xt)
    tpr, tnr = (called & yt).sum() / yt.sum(), (~called & ~yt).sum() / (~yt).sum()
    assert abs((tpr + tnr) / 2 - 0.5) < 0.08


def test_training_needs_both_classes() -> None:
    x, _ = _separable(20, 5)
    with pytest.raises(OmnibenchError, match="both classes"):
        train_svm(x, np.ones(20, dtype=bool))


def test_the_model_file_round_trips_and_a_damaged_one_is_refused(tmp_path) -> None:
    x, y = _separable(200, 6)
    model = train_svm(x, y)
    path = tmp_path / "model.json"
    sha = save_model(path, model)
    back = load_model(path, sha)
    xt, _ = _separable(300, 7)
    assert np.array_equal(back.is_vehicle(xt), model.is_vehicle(xt))
    assert np.allclose(back.mean, model.mean) and np.allclose(back.scale, model.scale)
    doc = json.loads(path.read_text())
    assert set(doc) >= {"mean", "scale", "opencv_svm"} and doc["features"] == list(FEATURE_NAMES)
    text = path.read_text()
    path.write_text(text.replace("support_vectors", "support_vectorz"))
    with pytest.raises(OmnibenchError, match="damaged classifier model"):
        load_model(path, sha)
    path.write_text('{"format": 1}')
    import hashlib

    with pytest.raises(OmnibenchError, match="not a classifier model"):
        load_model(path, hashlib.sha256(path.read_bytes()).hexdigest())
    with pytest.raises(OmnibenchError, match="cannot read"):
        load_model(tmp_path / "missing.json", sha)


def _detection(x: float, y: float, w: float, h: float, area: float) -> Detection:
    return Detection(Box(x, y, w, h), (x + w / 2, y + h / 2), (x + w / 2, y + h), int(2 * (w + h)), area)


def test_blob_features_of_a_filled_box_and_a_triangle() -> None:
    mask = np.zeros((40, 60), np.uint8)
    mask[10:20, 5:25] = 255  # a filled 20 x 10 rectangle: solidity 1
    f = blob_features(mask, _detection(5, 10, 20, 10, 200), periodic=False)
    assert f == pytest.approx([np.log(200), np.log(2.0), np.log(20), 1.0], abs=1e-5)
    tri = np.zeros((40, 60), np.uint8)
    for r in range(20):
        tri[10 + r, 30:30 + r + 1] = 255  # a right triangle: convex, solidity near 1
    t = blob_features(tri, _detection(30, 10, 20, 20, float((tri > 0).sum())), periodic=False)
    assert t[3] == pytest.approx(1.0, abs=0.05)
    ring = np.zeros((40, 60), np.uint8)
    ring[5:35, 35:55] = 255
    ring[8:32, 38:52] = 0  # a hollow frame: far from convex
    r = blob_features(ring, _detection(35, 5, 20, 30, float((ring > 0).sum())), periodic=False)
    assert r[3] < 0.5


def test_a_blob_across_the_seam_has_the_features_of_the_same_blob_inside() -> None:
    mask = np.zeros((20, 100), np.uint8)
    mask[5:15, 95:100] = 255
    mask[5:15, 0:5] = 255
    inside = np.zeros((20, 100), np.uint8)
    inside[5:15, 40:50] = 255
    a = blob_features(mask, _detection(95, 5, 10, 10, 100), periodic=True)
    b = blob_features(inside, _detection(40, 5, 10, 10, 100), periodic=True)
    assert np.allclose(a, b)


class _Fixed:
    latency = 0
    method_kind = "reconstruction"
    display_name = "fixed"
    front_end_settings = None

    def __init__(self, output: DetectorOutput) -> None:
        self.output = output

    def reset(self, info) -> None:  # noqa: ANN001
        pass

    def process(self, frame, i):  # noqa: ANN001, ANN201
        return self.output

    def flush(self):  # noqa: ANN201
        return []


def test_the_classified_detector_keeps_the_vehicles_only() -> None:
    mask = np.zeros((40, 100), np.uint8)
    mask[5:25, 10:50] = 255  # large: a vehicle
    mask[30:34, 70:72] = 255  # small: not
    big, small = _detection(10, 5, 40, 20, 800), _detection(70, 30, 2, 4, 8)
    x = np.array([blob_features(mask, big, False), blob_features(mask, small, False)] * 10)
    y = np.array([True, False] * 10)
    model = train_svm(x, y)
    out = DetectorOutput(3, mask, (big, small), (100, 40), periodic=False, stage_ms={"contours": 1.0})
    kept = ClassifiedDetector(_Fixed(out), model).process(np.zeros((40, 100, 3), np.uint8), 3)  # type: ignore[arg-type]
    assert kept is not None and kept.detections == (big,) and kept.mask is mask
    assert set(kept.stage_ms) == {"contours", "classify"}
