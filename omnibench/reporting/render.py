"""Overlay videos of a job: what [P] Fig. 14 shows, drawn on the clip's own frames.

[P] Fig. 14 (Sec. IV-B): green circumscribing rectangles of the detected objects, red
dots at their centres (the detected positions ``p_det``) and white crosses at the
estimated positions ``p_est``. The overlay adds the track ids and the ground-truth
boxes (yellow, with class), so a viewer can see misses and false positives. Tracks that
are coasting (no detection associated in that frame) get a small grey cross without id,
so that many coasting tracks do not hide the associated ones.

Frames are brought to the detector's processing image first: dual-fisheye frames are
converted to ERP with the clip's :class:`omnibench.camera.dualfisheye.ErpConverter`
(lens calibration and zenith rotation, :func:`omnibench.clips.camera.converter_for`,
as the detectors' front end does), then every frame is resized to the job's ``image_size``. Ground-truth
boxes are scaled from the clip's reference frame to that size. Boxes that cross the ERP
seam are drawn at both edges.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from omnibench import storage
from omnibench.camera import rotated
from omnibench.clips.model import Clip, GroundTruthObject
from omnibench.errors import OmnibenchError
from omnibench.reporting.frames import frames_at
from omnibench.rundir import EvalJobEntry, RunDirectory

DETECTION_BGR = (0, 200, 0)
CENTRE_BGR = (0, 0, 255)
ESTIMATE_BGR = (255, 255, 255)
GROUND_TRUTH_BGR = (0, 215, 255)
TRACK_ID_BGR = (255, 255, 255)
COASTING_BGR = (160, 160, 160)


@dataclass(frozen=True)
class OverlayTables:
    """The stored records of one job that the overlay draws.

    Parameters
    ----------
    detections : DataFrame
        Detection table (:data:`omnibench.records.DETECTION_COLUMNS`).
    tracks : DataFrame or None
        Track table (:data:`omnibench.records.TRACK_COLUMNS`) of one tracker, or None.
    image_size : tuple of int
        ``(width, height)`` of the detector's image the tables refer to.
    periodic : bool
        True when that image is ERP (x wraps at the width).
    """

    detections: pd.DataFrame
    tracks: pd.DataFrame | None
    image_size: tuple[int, int]
    periodic: bool


def load_overlay_tables(run: RunDirectory, entry: EvalJobEntry, tracker: str | None) -> OverlayTables:
    """The stored tables of one clip x detector (and tracker) of a run directory."""
    image_size, periodic = run.image_size(entry)
    tracks = run.tracks(entry, tracker) if tracker is not None else None
    return OverlayTables(run.detections(entry), tracks, image_size, periodic)


def processing_frames(clip: Clip, image_size: tuple[int, int]) -> Iterator[np.ndarray]:
    """The clip's frames as the detector saw them: ERP-converted when dual-fisheye, resized to ``image_size``."""
    converter = None
    if clip.info.projection == "dual_fisheye":
        from omnibench.clips.camera import converter_for

        converter = converter_for(clip.info, tuple(image_size))
    for frame in clip.frames():
        if converter is not None:
            frame = converter.convert(frame)
        if (frame.shape[1], frame.shape[0]) != tuple(image_size):
            frame = cv2.resize(frame, tuple(image_size), interpolation=cv2.INTER_AREA)
        yield frame


def draw_overlay(frame: np.ndarray, detections: pd.DataFrame, tracks: pd.DataFrame | None,
                 ground_truth: tuple[GroundTruthObject, ...], gt_scale: tuple[float, float],
                 periodic: bool) -> np.ndarray:
    """Draw one frame's overlay on a copy of ``frame`` (BGR ``uint8``, the processing image).

    Parameters
    ----------
    frame : ndarray
        The processing image.
    detections : DataFrame
        This frame's rows of the detection table.
    tracks : DataFrame or None
        This frame's rows of the track table.
    ground_truth : tuple of GroundTruthObject
        This frame's ground truth (reference-frame boxes).
    gt_scale : tuple of float
        ``(sx, sy)`` from the reference frame to the processing image.
    periodic : bool
        Draw seam-crossing boxes at both edges.
    """
    out = frame.copy()
    width = out.shape[1] if periodic else None
    thick = max(1, round(out.shape[1] / 640))
    for obj in ground_truth:
        if obj.ignore:
            continue
        b = obj.box.scaled(*gt_scale)
        _box(out, (b.x, b.y, b.w, b.h), GROUND_TRUTH_BGR, thick, width, obj.angle_deg)
        _label(out, obj.cls, (b.x, b.y + b.h + 12 * thick), GROUND_TRUTH_BGR, thick, width)
    for x, y, w, h, cx, cy in _columns(detections, ("x", "y", "w", "h", "cx", "cy")):
        _box(out, (x, y, w, h), DETECTION_BGR, thick, width)
        cv2.circle(out, (round(cx), round(cy)), 2 + thick, CENTRE_BGR, -1, cv2.LINE_AA)
    if tracks is not None:
        for track_id, ex, ey, det in _columns(tracks, ("track_id", "est_x", "est_y", "det")):
            if det < 0:  # coasting: no detection this frame; a small grey cross, no id
                cv2.drawMarker(out, (round(ex), round(ey)), COASTING_BGR, cv2.MARKER_CROSS, 4 + 2 * thick, 1,
                               cv2.LINE_AA)
                continue
            cv2.drawMarker(out, (round(ex), round(ey)), ESTIMATE_BGR, cv2.MARKER_CROSS, 8 + 4 * thick, thick,
                           cv2.LINE_AA)
            _label(out, str(int(track_id)), (ex + 4 * thick, ey - 4 * thick), TRACK_ID_BGR, thick, width)
    return out


def render_video(clip: Clip, tables: OverlayTables, out: str | Path, start: int = 0, stop: int | None = None,
                 fps: float | None = None) -> Path:
    """Write the overlay of frames ``[start, stop)`` as an mp4 (``mp4v``), atomically.

    Parameters
    ----------
    clip : Clip
        The clip the job ran on (frames and ground truth).
    tables : OverlayTables
        The job's stored records.
    out : str or Path
        Output ``.mp4`` file.
    start, stop : int
        Frame range (``stop`` None = to the end of the clip).
    fps : float, optional
        Frame rate of the video (default: the clip's).

    Raises
    ------
    OmnibenchError
        An empty frame range, or a video the codec cannot open.
    """
    out = Path(out)
    if out.suffix.lower() != ".mp4":
        raise OmnibenchError(str(out), "the overlay video must be an .mp4 file")
    stop = clip.info.num_frames if stop is None else min(stop, clip.info.num_frames)
    if not 0 <= start < stop:
        raise OmnibenchError(str(out), f"empty frame range [{start}, {stop}) for clip {clip.info.clip_id!r} "
                                       f"of {clip.info.num_frames} frames")
    rate = float(fps or clip.info.fps or 25.0)

    def write(tmp: Path) -> None:
        # the container is chosen from the file extension, so encode to a .mp4 sibling first
        video = tmp.with_name(tmp.name + ".mp4")
        writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"mp4v"), rate, tuple(tables.image_size))
        try:
            if not writer.isOpened():
                raise OmnibenchError(str(out), "OpenCV cannot open an mp4v video writer here")
            for _, image in _overlays(clip, tables, start, stop):
                writer.write(image)
            writer.release()
            os.replace(video, tmp)
        finally:
            writer.release()
            video.unlink(missing_ok=True)

    return storage.atomic_write(out, write)


def render_strip(clip: Clip, tables: OverlayTables, frames: int = 4, start: int = 0, stop: int | None = None,
                 width: int = 1280) -> bytes:
    """A PNG strip of ``frames`` evenly spaced overlay frames stacked vertically, for the HTML report.

    Frames are chosen among those with detections in ``[start, stop)`` (all frames when
    there are none), evenly spaced; the strip is at most ``width`` pixels wide (never upscaled).
    """
    stop = clip.info.num_frames if stop is None else min(stop, clip.info.num_frames)
    with_dets = sorted({int(f) for f in tables.detections["frame"] if start <= f < stop})
    pool = with_dets or list(range(start, stop))
    if not pool:
        raise OmnibenchError(clip.info.source or clip.info.clip_id, f"no frames in [{start}, {stop}) to draw")
    picks = sorted({pool[round(i)] for i in np.linspace(0, len(pool) - 1, min(frames, len(pool)))})
    images = []
    for index, image in _overlays(clip, tables, picks[0], picks[-1] + 1, only=set(picks)):
        out_w = min(width, image.shape[1])
        scale = out_w / image.shape[1]
        small = cv2.resize(image, (out_w, max(1, round(image.shape[0] * scale))), interpolation=cv2.INTER_AREA)
        cv2.putText(small, f"frame {index}", (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (255, 255, 255), 2, cv2.LINE_AA)
        images.append(small)
    ok, png = cv2.imencode(".png", np.vstack(images))
    if not ok:
        raise OmnibenchError(clip.info.clip_id, "PNG encoding of the overlay strip failed")
    return png.tobytes()


def _overlays(clip: Clip, tables: OverlayTables, start: int, stop: int,
              only: set[int] | None = None) -> Iterator[tuple[int, np.ndarray]]:
    """Overlay frames ``[start, stop)`` (only those in ``only`` when given), with their index."""
    ref_w, ref_h = clip.info.ref_size
    w, h = tables.image_size
    scale = (w / ref_w, h / ref_h)
    dets = _by_frame(tables.detections, start, stop)
    tracks = _by_frame(tables.tracks, start, stop) if tables.tracks is not None else {}
    empty_d = tables.detections.iloc[0:0]
    empty_t = tables.tracks.iloc[0:0] if tables.tracks is not None else None
    # a few frames (the report's strip): only those are read and converted (frames.frames_at)
    frames = enumerate(processing_frames(clip, tables.image_size)) if only is None else \
        frames_at(clip, tables.image_size, only)
    for index, frame in frames:
        if index >= stop:
            break
        if index < start or (only is not None and index not in only):
            continue
        yield index, draw_overlay(frame, dets.get(index, empty_d),
                                  tracks.get(index, empty_t) if tables.tracks is not None else None,
                                  clip.objects(index), scale, tables.periodic)


def _by_frame(table: pd.DataFrame, start: int, stop: int) -> Mapping[int, pd.DataFrame]:
    part = table[(table["frame"] >= start) & (table["frame"] < stop)]
    return {int(f): rows for f, rows in part.groupby("frame", sort=True)}


def _columns(table: pd.DataFrame, names: tuple[str, ...]) -> np.ndarray:
    """Rows of ``names`` as a float array (one Series access per column, no intermediate DataFrame)."""
    if len(table) == 0:
        return np.empty((0, len(names)))
    return np.column_stack([table[n].to_numpy(dtype=float) for n in names])


def _box(img: np.ndarray, box: tuple[float, float, float, float], colour: tuple[int, int, int], thick: int,
         width: int | None, angle_deg: float = 0.0) -> None:
    """Draw a box (rotated by ``angle_deg`` about its centre when non-zero), at both edges across the seam."""
    x, y, w, h = box
    if width is not None:
        x %= width
    for dx in _copies(x, w, width):
        if angle_deg:
            points = np.round(rotated.corners(x + dx, y, w, h, angle_deg)).astype(np.int32)
            cv2.polylines(img, [points], True, colour, thick, cv2.LINE_8)
        else:
            cv2.rectangle(img, (round(x + dx), round(y)), (round(x + dx + w), round(y + h)), colour, thick, cv2.LINE_8)


def _label(img: np.ndarray, text: str, at: tuple[float, float], colour: tuple[int, int, int], thick: int,
           width: int | None) -> None:
    x, y = at
    if width is not None:
        x %= width
    org = (round(x), round(y))
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, 0.4 * thick, (0, 0, 0), thick + 2, cv2.LINE_AA)
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, 0.4 * thick, colour, thick, cv2.LINE_AA)


def _copies(x: float, w: float, width: int | None) -> tuple[float, ...]:
    """Shifts at which a box (``x`` wrapped) is drawn: itself, plus one period left when it crosses the seam."""
    if width is None:
        return (0.0,)
    return (0.0, -float(width)) if x + w > width else (0.0,)
