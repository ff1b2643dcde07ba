"""The galleries' crops read only the source rows their remap reads, from the strips of the packed store.

``frames.source_rows`` gives rows holding every row ``cv2.remap`` reads for a window (``y`` and ``y + 1`` of each
output pixel, inside the frame); ``frames.regions_at`` on a clip whose store is cut in thin strips passes them to
the store, which decodes fewer rows, and the patches are the bytes of the whole-frame path.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest

from omnibench.clips.formats.native import read_native
from omnibench.clips.packed import codec
from omnibench.clips.packed.noise import SensorFrame
from omnibench.clips.packed.reader import PackedReader
from omnibench.clips.packed.writer import PackedWriter
from omnibench.clips.sources import PackedSource
from omnibench.clips.synth.generate import generate_clip
from omnibench.clips.synth.presets import scene_for
from omnibench.reporting.crops import crop_window
from omnibench.reporting.failures import FN, FP, FailureCase
from omnibench.reporting.frames import frames_at, regions_at, source_rows

#: Processing size of the tests (the clip is rendered at twice that width, 160 source rows).
SIZE = (160, 80)
#: Rows of a strip of the re-cut store: 20 strips of a 160-row frame.
STRIP = 8


def _recut(store: Path, out: Path, strip_rows: int) -> Path:
    """The frames of ``store`` written again with strips of ``strip_rows`` rows (same clean frames and noise)."""
    reader = PackedReader(store)
    bank = reader._noise_bank()
    writer = PackedWriter(out, reader.size, reader.keyframe_interval, strip_rows=strip_rows)
    for i in range(len(reader)):
        row = reader.layout.index[reader.layout.header.bank_blocks + i]
        writer.write(SensorFrame(np.array(reader.clean(i)), bank, (int(row["dy"]), int(row["dx"]))))
    writer.release()
    return out


@pytest.fixture(scope="module")
def clips(tmp_path_factory):
    folder: Path = tmp_path_factory.mktemp("crop_strips")
    clip = read_native(generate_clip(scene_for("sunny"), folder / "clip", seed=4, seconds=8.0, fps=10,
                                     size=(320, 160)))
    thin = _recut(clip.open_frames.path, folder / "thin.obf", STRIP)
    return clip, replace(clip, open_frames=PackedSource(thin, clip.info.fps))


def _case(frame: int, box: tuple[float, float, float, float], kind: str = FN) -> FailureCase:
    return FailureCase(kind, "c", frame, "car", "5-10", box, 7.0)


CASES = [_case(5, (40.0, 30.0, 6.0, 8.0)), _case(5, (150.0, 20.0, 9.0, 5.0), FP),  # across the seam
         _case(12, (0.0, 0.0, 4.0, 4.0)), _case(31, (120.0, 70.0, 20.0, 12.0)),      # top-left, bottom edge
         _case(33, (70.0, 38.0, 5.0, 5.0)), _case(34, (10.0, 45.0, 4.0, 4.0)),
         _case(79, (80.0, 40.0, 3.0, 3.0))]


def _windows() -> dict[int, list]:
    out: dict[int, list] = {}
    for case in CASES:
        out.setdefault(case.frame, []).append(crop_window(case, (SIZE[1], SIZE[0]), periodic=True))
    return out


def test_source_rows_span_the_rows_bilinear_remap_reads_window_by_window() -> None:
    map1 = np.zeros((3, 4, 2), np.int16)
    map1[..., 1] = [[-5, -1, 0, 20], [9, 9, 8, 3], [20, 2, 7, 0]]  # y per output pixel of a 10-row source
    a = (np.array([0]), np.array([0, 1]))        # y -5, -1: rows -5, -4, -1, 0 -> 0
    b = (np.array([1]), np.array([2, 3]))        # y 8, 3: rows 3 to 9 (9 read for y = 8; 10 is outside)
    c = (np.array([2]), np.array([1, 2]))        # y 2, 7: rows 2 to 8
    outside = (np.array([0]), np.array([3]))     # y 20: no row of the frame
    assert source_rows(map1, [a], 10).tolist() == [0]
    assert source_rows(map1, [a, c], 10).tolist() == [0, 2, 3, 4, 5, 6, 7, 8]
    assert source_rows(map1, [b], 10).tolist() == list(range(3, 10))
    assert source_rows(map1[..., 1].copy(), [a, b, c], 10).tolist() == [0, *range(2, 10)]  # the y plane alone
    assert source_rows(map1, [outside], 10).tolist() == [] == source_rows(map1, [], 10).tolist()


def test_a_windows_remap_from_its_source_rows_alone_is_its_remap_from_the_whole_frame(clips) -> None:
    from omnibench.clips.camera import converter_for

    clip, _ = clips
    converter = converter_for(clip.info, SIZE)
    map1, map2 = converter.maps
    frame = next(iter(clip.frames()))
    for rows, cols in _windows()[5]:
        m1 = np.ascontiguousarray(map1[np.ix_(rows, cols)])
        m2 = np.ascontiguousarray(map2[np.ix_(rows, cols)])
        need = source_rows(map1, [(rows, cols)], frame.shape[0])
        assert 0 < len(need) < frame.shape[0]
        only = np.zeros_like(frame)
        only[need] = frame[need]
        whole = cv2.remap(frame, m1, m2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
        assert np.array_equal(cv2.remap(only, m1, m2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT), whole)


def test_patches_from_strips_are_the_processing_images_pixels(clips, monkeypatch) -> None:
    clip, thin = clips
    windows = _windows()
    images = dict(frames_at(clip, SIZE, windows))  # the whole-frame path, on the clip's own store
    decoded: list[int] = []
    original = codec.decompress

    def counting(blob, shape):
        decoded.append(int(np.prod(shape)))
        return original(blob, shape)

    thin.open_frames._reader._noise_bank()
    monkeypatch.setattr(codec, "decompress", counting)
    got = list(regions_at(thin, SIZE, windows))
    assert [i for i, _ in got] == sorted(windows)
    for index, patches in got:
        for (rows, cols), patch in zip(windows[index], patches, strict=True):
            assert np.array_equal(patch, images[index][np.ix_(rows, cols)]), index
    partial = sum(decoded)
    decoded.clear()
    list(thin.open_frames.frames_at(windows))  # the same frames read whole
    assert partial < 0.8 * sum(decoded)  # the strips of the crops' rows alone were decoded


def test_the_rows_reach_the_store_only_where_windows_are_remapped_alone(clips, monkeypatch) -> None:
    _, thin = clips
    seen: list[object] = []
    original = PackedReader.frames_at

    def spy(self, indices, rows=None):
        seen.append(rows)
        return original(self, indices, rows)

    monkeypatch.setattr(PackedReader, "frames_at", spy)
    windows = _windows()
    list(regions_at(thin, SIZE, windows))
    assert isinstance(seen[-1], dict) and sorted(seen[-1]) == sorted(windows)
    assert all(0 < len(r) < 160 for r in seen[-1].values())
    list(frames_at(thin, SIZE, windows))  # whole processing images: whole frames
    assert seen[-1] is None
