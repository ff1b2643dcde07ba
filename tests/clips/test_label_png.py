"""The label images a synthetic clip's store writes read back exactly (unfiltered PNG, ``docs/frames.md``)."""

from __future__ import annotations

import numpy as np

from omnibench.clips.labels import LABEL_CODES, LabelFolder
from omnibench.clips.synth.framestore import FrameStore


def test_label_images_round_trip_and_stay_small(tmp_path):
    rng = np.random.default_rng(3)
    labels = []
    for k in range(3):
        lab = np.full((64, 128), 85, np.uint8)
        lab[8:56] = 0
        lab[20 + k:30 + k, 10:40] = 255
        lab[30 + k:34 + k, 12:44] = 50
        lab[40:44, 60:70] = rng.choice(np.array(LABEL_CODES, np.uint8), (4, 10))
        labels.append(lab)
    with FrameStore(tmp_path, 10.0, (128, 64), num_frames=3) as store:
        for lab in labels:
            store.write(np.zeros((64, 128, 3), np.uint8), lab)
    folder = LabelFolder(tmp_path / "labels", (128, 64), 3)
    for k, lab in enumerate(labels):
        assert np.array_equal(folder(k), lab)
        assert folder.path_of(k).stat().st_size < 2000  # a flat label image compresses without row filters
