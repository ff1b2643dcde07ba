"""The overlay strip reads and converts only the frames it draws, and they are the frames the detector saw.

``frames.frames_at`` gives, byte for byte, the processing images that ``render.processing_frames`` gives
for the same indices (dual-fisheye -> ERP, resize), whether the frame store is read at those frames alone
(random access) or in a row, and for a frame source without random access.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from omnibench.clips.formats.native import read_native
from omnibench.clips.synth.generate import generate_clip
from omnibench.clips.synth.presets import scene_for
from omnibench.errors import OmnibenchError
from omnibench.reporting import frames as frames_module
from omnibench.reporting.frames import RANDOM_ACCESS_COST, frames_at
from omnibench.reporting.render import processing_frames

#: Processing size of the tests (the clip is rendered at twice that width).
SIZE = (160, 80)


@pytest.fixture(scope="module")
def clip(tmp_path_factory):
    folder: Path = tmp_path_factory.mktemp("strip_clip")
    return read_native(generate_clip(scene_for("sunny"), folder / "clip", seed=4, seconds=8.0, fps=10,
                                     size=(320, 160)))


@pytest.fixture(scope="module")
def reference(clip):
    """Every processing image of the clip, read in a row and converted as the overlay video does."""
    return list(processing_frames(clip, SIZE))


def _assert_same(got, reference, indices):
    assert [i for i, _ in got] == sorted(set(indices))
    for index, image in got:
        assert image.shape == (SIZE[1], SIZE[0], 3)
        assert np.array_equal(image, reference[index]), index


def test_the_clip_is_dual_fisheye_so_every_frame_is_remapped(clip):
    assert clip.info.projection == "dual_fisheye"
    assert callable(getattr(clip.open_frames, "frame", None))


class _RandomAccessOnly:
    """A frame source that can only be read frame by frame (reading it in a row fails the test)."""

    def __init__(self, source):
        self.source = source

    def frame(self, i: int) -> np.ndarray:
        return self.source.frame(i)

    def __call__(self):
        raise AssertionError("the clip was read in a row")


def test_a_few_late_frames_are_read_alone_and_equal_the_frames_read_in_a_row(clip, reference):
    indices = [79, 61, 70]
    assert len(indices) * RANDOM_ACCESS_COST < max(indices) + 1  # the random-access branch
    alone = replace(clip, open_frames=_RandomAccessOnly(clip.open_frames))
    _assert_same(list(frames_at(alone, SIZE, indices)), reference, indices)


def test_many_frames_are_read_in_a_row_and_stop_after_the_last(clip, reference):
    indices = list(range(0, 12, 2))
    assert len(indices) * RANDOM_ACCESS_COST >= max(indices) + 1  # the sequential branch
    _assert_same(list(frames_at(clip, SIZE, indices)), reference, indices)


def test_a_source_without_random_access_gives_the_same_frames(clip, reference):
    plain = replace(clip, open_frames=lambda: iter(list(clip.frames())))
    indices = [3, 78]
    _assert_same(list(frames_at(plain, SIZE, indices)), reference, indices)


def test_indices_past_the_end_or_none_give_nothing_more(clip, reference):
    _assert_same(list(frames_at(clip, SIZE, [78, 400])), reference, [78])
    assert list(frames_at(clip, SIZE, [])) == []


def test_the_converter_checks_the_frame_size_as_before(clip):
    small = replace(clip, open_frames=lambda: iter([np.zeros((10, 20, 3), np.uint8)] * 80))
    with pytest.raises(OmnibenchError, match="dual-fisheye frame is 20x10"):
        list(frames_at(small, SIZE, [1]))


def test_the_remap_shortcut_is_the_converters_own_conversion(clip):
    """Without a blend band the shortcut is ``cv2.remap`` with the converter's maps: the converter's bytes."""
    from omnibench.clips.camera import converter_for

    converter = converter_for(clip.info, SIZE)
    frame = next(clip.frames())
    assert converter.blend_deg == 0.0
    assert np.array_equal(frames_module._to_erp(converter, frame), converter.convert(frame))
