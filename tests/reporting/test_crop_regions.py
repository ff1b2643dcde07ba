"""The galleries' crops read only the frames they need and convert only the pixels they show, byte for byte.

``PackedReader.frames_at`` decodes each keyframe run once and gives the frames ``frame(i)`` gives;
``frames.regions_at`` gives the pixels ``np.ix_(rows, cols)`` of the processing images that
``frames.frames_at`` gives (the dual-fisheye remap at those pixels alone), across the ERP seam and
at the image's edges; ``crops.crop_patch`` of such a patch is ``crops.crop_case`` of the whole image.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from omnibench.clips.formats.native import read_native
from omnibench.clips.synth.generate import generate_clip
from omnibench.clips.synth.presets import scene_for
from omnibench.reporting.crops import crop_case, crop_patch, crop_window
from omnibench.reporting.failures import FN, FP, FailureCase
from omnibench.reporting.frames import frames_at, regions_at

#: Processing size of the tests (the clip is rendered at twice that width).
SIZE = (160, 80)


@pytest.fixture(scope="module")
def clip(tmp_path_factory):
    folder: Path = tmp_path_factory.mktemp("crop_clip")
    return read_native(generate_clip(scene_for("sunny"), folder / "clip", seed=4, seconds=8.0, fps=10,
                                     size=(320, 160)))


def _case(frame: int, box: tuple[float, float, float, float], kind: str = FN) -> FailureCase:
    return FailureCase(kind, "c", frame, "car", "5-10", box, 7.0)


def test_the_store_reads_chosen_frames_as_it_reads_each_alone(clip):
    reader = clip.open_frames._reader
    interval = reader.keyframe_interval
    assert interval < 80  # several keyframe runs in the clip
    indices = [interval + 3, 2, interval + 1, 0, 79, 2, 500, -1]
    got = list(reader.frames_at(indices))
    assert [i for i, _ in got] == [0, 2, interval + 1, interval + 3, 79]
    for i, frame in got:
        assert np.array_equal(frame, reader.frame(i)), i
        assert frame.flags.writeable
    assert list(reader.frames_at([])) == []


def test_the_store_decodes_each_keyframe_run_once_up_to_its_last_wanted_frame(clip, monkeypatch):
    reader = clip.open_frames._reader
    interval = reader.keyframe_interval
    decoded: list[int] = []
    original = type(reader)._clean

    def counting(self, fh, i, previous):
        decoded.append(i)
        return original(self, fh, i, previous)

    monkeypatch.setattr(type(reader), "_clean", counting)
    list(reader.frames_at([1, 3, interval + 2]))
    assert decoded == [0, 1, 2, 3, interval, interval + 1, interval + 2]


def _windows(cases: list[FailureCase]) -> dict[int, list]:
    out: dict[int, list] = {}
    for case in cases:
        out.setdefault(case.frame, []).append(crop_window(case, (SIZE[1], SIZE[0]), periodic=True))
    return out


CASES = [_case(5, (40.0, 30.0, 6.0, 8.0)), _case(5, (150.0, 20.0, 9.0, 5.0), FP),  # across the seam
         _case(41, (0.0, 0.0, 4.0, 4.0)), _case(41, (120.0, 70.0, 20.0, 12.0)),      # top-left, bottom edge
         _case(79, (80.0, 40.0, 3.0, 3.0))]


def test_patches_are_the_processing_images_pixels(clip):
    windows = _windows(CASES)
    images = dict(frames_at(clip, SIZE, windows))
    got = list(regions_at(clip, SIZE, windows))
    assert [i for i, _ in got] == sorted(windows)
    for index, patches in got:
        for (rows, cols), patch in zip(windows[index], patches, strict=True):
            assert np.array_equal(patch, images[index][np.ix_(rows, cols)]), index


def test_a_source_without_selective_reading_gives_the_same_patches(clip):
    windows = _windows(CASES)
    plain = replace(clip, open_frames=lambda: iter(list(clip.frames())))
    for (i, a), (j, b) in zip(regions_at(plain, SIZE, windows), regions_at(clip, SIZE, windows), strict=True):
        assert i == j
        assert all(np.array_equal(p, q) for p, q in zip(a, b, strict=True))


def test_a_crop_of_its_patch_is_the_crop_of_the_whole_image(clip):
    images = dict(frames_at(clip, SIZE, [5, 41]))
    for case in CASES[:4]:
        image = images[case.frame]
        rows, cols = crop_window(case, image.shape[:2], periodic=True)
        whole = crop_case(image, case, periodic=True)
        assert whole.shape == (168, 168, 3)
        assert np.array_equal(crop_patch(image[np.ix_(rows, cols)], case), whole)
    rows, cols = crop_window(CASES[1], (SIZE[1], SIZE[0]), periodic=True)
    assert cols.min() == 0 and cols.max() == SIZE[0] - 1  # the FP crop continues across the seam


def test_false_detections_distances_all_at_once_are_each_boxs_distance(clip):
    import math

    from omnibench.camera.ground import GroundGeometry
    from omnibench.camera.seam import Box
    from omnibench.evaluation.ground_truth import geometry_at
    from omnibench.reporting import gallery

    geometry = geometry_at(clip.info, SIZE)
    assert isinstance(geometry, GroundGeometry)  # the vectorised branch
    rng = np.random.default_rng(2)
    boxes = np.column_stack([rng.uniform(0, 160, 200), rng.uniform(0, 80, 200), rng.uniform(1, 30, 200),
                             rng.uniform(1, 30, 200)])
    boxes[:3, 1], boxes[:3, 3] = 0.0, 1.0  # above the horizon: no distance
    got = gallery._distances(lambda clip_id: clip, {("d", "c"): (SIZE, True)}, "d")("c", boxes)
    for (x, y, w, h), d in zip(boxes, got, strict=True):
        each = geometry.box_distance(Box(float(x), float(y), float(w), float(h)))
        assert (math.isnan(d) and (each is None or not math.isfinite(each))) or d == each
    assert np.isnan(got[:3]).all() and np.isfinite(got[3:]).any()
