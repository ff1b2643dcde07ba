"""Property tests: any valid ground truth survives native and MOT round trips (to the formats' precision)."""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from omnibench.camera.seam import Box
from omnibench.clips.classes import ClassMap
from omnibench.clips.formats.mot import RULE_OFFSETS, WRITE_CODES, read_mot_ground_truth, write_mot
from omnibench.clips.formats.native import read_native, write_native
from omnibench.clips.model import CANONICAL_CLASSES, ClipInfo, GroundTruthObject
from omnibench.clips.motion import with_motion_state
from tests.clips.clips_factory import outside_allowed, same_objects, write_video

W, H, N = 200, 100, 8
coord = st.floats(min_value=0, max_value=W - 0.001, allow_nan=False).map(lambda v: round(v, 3))
size = st.floats(min_value=0, max_value=80, allow_nan=False).map(lambda v: round(v, 3))
obj = st.builds(lambda tid, cls, x, y, w, h, ign: GroundTruthObject(tid, cls, Box(x, min(y, H), w, h), ignore=ign),
                st.integers(1, 40), st.sampled_from(CANONICAL_CLASSES), coord, coord, size, size, st.booleans())
frames = st.dictionaries(st.integers(0, N - 1), st.lists(obj, max_size=5, unique_by=lambda o: o.track_id), max_size=N)


@pytest.fixture(scope="module")
def video(tmp_path_factory):
    return write_video(tmp_path_factory.mktemp("prop") / "v.mkv", N, (W, H))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(gt=frames, projection=st.sampled_from(["equirect", "perspective"]))
def test_native_and_mot_round_trips(video, gt, projection):
    gt = {f: tuple(objs) for f, objs in gt.items() if objs}
    info = ClipInfo("p", 10.0, (W, H), N, projection)
    with tempfile.TemporaryDirectory(dir=video.parent) as d:
        native = read_native(write_native(Path(d) / "c.omnibench.json", info, gt, frames=video), outside_allowed())
        assert dict(native.ground_truth.items()) == with_motion_state(info, gt)
        gt_txt = write_mot(Path(d) / "mot", info, gt)
        codes = {str(code + off): (cls, rule) for rule, off in RULE_OFFSETS.items() for cls, code in WRITE_CODES.items()}
        labels = {**{str(code): cls for cls, code in WRITE_CODES.items()}, **{c: v[0] for c, v in codes.items()}}
        back, has_ids, _ = read_mot_ground_truth(gt_txt, ClassMap(labels), N, W if projection == "equirect" else None,
                                              rules={c: v[1] for c, v in codes.items()})
        same_objects(gt, back, tol=1e-3, fields=("track_id", "cls", "ignore", "ignore_rule"))
        assert has_ids
