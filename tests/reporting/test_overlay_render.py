"""Overlay rendering: what [P] Fig. 14 draws, where it draws it, and a playable mp4."""

from __future__ import annotations

import cv2
import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from omnibench.camera.seam import Box
from omnibench.cli import app
from omnibench.clips.model import GroundTruthObject
from omnibench.errors import OmnibenchError
from omnibench.records import DETECTION_COLUMNS, TRACK_COLUMNS
from omnibench.reporting.render import (
    CENTRE_BGR,
    COASTING_BGR,
    DETECTION_BGR,
    ESTIMATE_BGR,
    FP_BGR,
    GROUND_TRUTH_BGR,
    draw_overlay,
    load_overlay_tables,
    render_strip,
    render_video,
)
from omnibench.rundir import RunDirectory

FP_BGR_ARRAY = np.array(FP_BGR)


def _table(rows: list[dict], columns: dict[str, str]) -> pd.DataFrame:
    return pd.DataFrame([{c: r.get(c, 0) for c in columns} for r in rows], columns=list(columns)).astype(columns)


def _near(image: np.ndarray, x: int, y: int, colour: tuple[int, int, int], radius: int = 1) -> bool:
    patch = image[y - radius:y + radius + 1, x - radius:x + radius + 1].reshape(-1, 3)
    return bool((np.abs(patch.astype(int) - colour).sum(axis=1) < 60).any())


def test_overlay_draws_box_centre_estimate_and_ground_truth_where_they_are():
    frame = np.full((100, 200, 3), 90, np.uint8)
    dets = _table([{"frame": 0, "det": 0, "x": 40, "y": 30, "w": 30, "h": 20, "cx": 55, "cy": 40}], DETECTION_COLUMNS)
    tracks = _table([{"frame": 0, "track_id": 7, "est_x": 120, "est_y": 70, "det": 0},
                     {"frame": 0, "track_id": 8, "est_x": 160, "est_y": 20, "det": -1}], TRACK_COLUMNS)
    gt = (GroundTruthObject(1, "vehicle", Box(5, 5, 20, 10)),)
    out = draw_overlay(frame, dets, tracks, gt, (1.0, 1.0), periodic=False)
    assert _near(out, 40, 40, DETECTION_BGR)  # left edge of the detection box
    assert _near(out, 55, 40, CENTRE_BGR)  # red dot at the detected centre
    assert _near(out, 120, 70, ESTIMATE_BGR, 0) and _near(out, 124, 70, ESTIMATE_BGR, 0)  # white cross arms
    assert _near(out, 5, 10, GROUND_TRUTH_BGR)
    assert _near(out, 160, 20, COASTING_BGR, 0) and not _near(out, 160, 20, ESTIMATE_BGR, 3)  # coasting: grey
    assert (frame == 90).all()  # the input frame is not modified


def test_box_across_the_seam_is_drawn_at_both_edges():
    frame = np.zeros((60, 200, 3), np.uint8)
    dets = _table([{"frame": 0, "det": 0, "x": 190, "y": 20, "w": 20, "h": 10, "cx": 0, "cy": 25}], DETECTION_COLUMNS)
    out = draw_overlay(frame, dets, None, (), (1.0, 1.0), periodic=True)
    assert _near(out, 190, 25, DETECTION_BGR)  # left edge, near the right border
    assert _near(out, 10, 25, DETECTION_BGR)  # right edge, continued at the left border
    flat = draw_overlay(frame, dets, None, (), (1.0, 1.0), periodic=False)
    assert not _near(flat, 10, 25, DETECTION_BGR)


def test_render_writes_a_playable_mp4_with_every_frame(scene_run, tmp_path):
    run = RunDirectory(scene_run)
    entry = run.eval_job("scene", "proposed")
    tables = load_overlay_tables(run, entry, "paper_kalman")
    clip = run.open_clip("scene")
    path = render_video(clip, tables, tmp_path / "overlay.mp4")
    cap = cv2.VideoCapture(str(path))
    frames = 0
    while True:
        ok, image = cap.read()
        if not ok:
            break
        frames += 1
        assert image.shape == (240, 480, 3)
    cap.release()
    assert frames == clip.info.num_frames == 96
    strip = cv2.imdecode(np.frombuffer(render_strip(clip, tables, frames=3, start=10), np.uint8), cv2.IMREAD_COLOR)
    assert strip.shape == (3 * 240, 480, 3)


def test_render_command_with_a_frame_range(scene_run, tmp_path):
    out, strip = tmp_path / "part.mp4", tmp_path / "part.png"
    result = CliRunner().invoke(app, ["render", str(scene_run), "--clip", "scene", "--detector", "mog2", "--out",
                                      str(out), "--start", "20", "--frames", "30", "--strip", str(strip)])
    assert result.exit_code == 0, result.output
    cap = cv2.VideoCapture(str(out))
    assert int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) == 30
    assert (int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)), int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT))) == (480, 240)
    cap.release()
    assert cv2.imread(str(strip)) is not None


def test_render_bad_input(scene_run, tmp_path):
    run = RunDirectory(scene_run)
    with pytest.raises(OmnibenchError, match="no job for clip 'nope'"):
        run.eval_job("nope", "proposed")
    entry = run.eval_job("scene", "mog2")
    with pytest.raises(OmnibenchError, match="did not run on detector 'mog2'"):
        load_overlay_tables(run, entry, "paper_kalman")
    tables = load_overlay_tables(run, entry, None)
    with pytest.raises(OmnibenchError, match=r"\.webm file .*\.mp4 file"):
        render_video(run.open_clip("scene"), tables, tmp_path / "x.avi")
    with pytest.raises(OmnibenchError, match="empty frame range"):
        render_video(run.open_clip("scene"), tables, tmp_path / "x.mp4", start=500)
    assert not (tmp_path / "x.mp4").exists()


def test_render_writes_webm_with_frame_numbers_and_a_legend(scene_run, tmp_path):
    run = RunDirectory(scene_run)
    entry = run.eval_job("scene", "mog2")
    tables = load_overlay_tables(run, entry, None)
    clip = run.open_clip("scene")
    path = render_video(clip, tables, tmp_path / "overlay.webm", start=10, stop=22)
    assert path.read_bytes()[:4] == b"\x1a\x45\xdf\xa3"  # an EBML (Matroska / WebM) file
    cap = cv2.VideoCapture(str(path))
    assert int(cap.get(cv2.CAP_PROP_FOURCC)).to_bytes(4, "little") == b"VP80"
    frames = []
    while True:
        ok, image = cap.read()
        if not ok:
            break
        frames.append(image)
    cap.release()
    assert len(frames) == 12
    corner = [f[:30, :110].astype(int) for f in frames]
    # the burned-in number changes from frame 10 to 11 (the scene's background there does not move)
    assert np.abs(corner[0] - corner[1]).max() > 100
    assert (frames[0][:30, :110] > 200).any()  # white text on the corner
    legend = frames[0][-90:, :150]
    assert np.abs(legend.astype(int) - FP_BGR_ARRAY).sum(axis=2).min() < 60  # the FP swatch of the legend
