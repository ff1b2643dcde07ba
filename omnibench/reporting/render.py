"""Overlay videos of a job: what [P] Fig. 14 shows, drawn on the clip's own frames.

[P] Fig. 14 (Sec. IV-B): circumscribing rectangles of the detected objects, red dots at
their centres (the detected positions ``p_det``) and white crosses at the estimated
positions ``p_est``. The overlay adds the track ids and the ground-truth boxes with their
class, and colours what the evaluation decided (``docs/metrics.md``, matching): a detection
box is green when it matched an object (TP), vermilion when it matched none (FP), pale
green when it is a second detection of a matched object (duplicate); a ground-truth box is
yellow when its object was found and sky blue when it was missed (FN); frames before the
scoring warm-up and ignored objects are grey. A legend in the lower left corner names the
colours and every frame carries its number. Labels never overlap (:mod:`omnibench.reporting.labels`).
Tracks that are coasting (no detection associated in that frame) get a small grey cross
without id, so that many coasting tracks do not hide the associated ones.

Frames are brought to the detector's processing image first: dual-fisheye frames are
converted to ERP with the clip's :class:`omnibench.camera.dualfisheye.ErpConverter`
(lens calibration and zenith rotation, :func:`omnibench.clips.camera.converter_for`,
as the detectors' front end does), then every frame is resized to the job's ``image_size``. Ground-truth
boxes are scaled from the clip's reference frame to that size. Boxes that cross the ERP
seam are drawn at both edges. Videos are VP8 WebM (plays in browsers) or mp4v
(:mod:`omnibench.reporting.video`).
"""

from __future__ import annotations

import os
from collections.abc import Collection, Iterator, Mapping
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
from omnibench.reporting.labels import LabelPlacer
from omnibench.reporting.video import format_of, open_writer
from omnibench.rundir import EvalJobEntry, RunDirectory

#: A detection that matched an object (TP); also every detection when no evaluation is given.
DETECTION_BGR = (0, 200, 0)
TP_BGR = DETECTION_BGR
#: A detection that matched no object (FP): vermilion.
FP_BGR = (0, 94, 213)
#: A second detection of an object already matched (neither TP nor FP).
DUPLICATE_BGR = (160, 230, 160)
#: A ground-truth object that was found (and every one when no evaluation is given).
GROUND_TRUTH_BGR = (0, 215, 255)
#: A ground-truth object that no detection matched (FN): sky blue.
FN_BGR = (233, 180, 86)
#: Not scored: a frame of the warm-up, an ignored object or detection.
UNSCORED_BGR = (190, 190, 190)
CENTRE_BGR = (0, 0, 255)
ESTIMATE_BGR = (255, 255, 255)
TRACK_ID_BGR = (255, 255, 255)
COASTING_BGR = (160, 160, 160)

#: Colour of a detection by its status in the match table.
DETECTION_STATUS_BGR = {"tp": TP_BGR, "fp": FP_BGR, "duplicate": DUPLICATE_BGR}
#: Colour of a ground-truth object by its status in the match table.
GROUND_TRUTH_STATUS_BGR = {"matched": GROUND_TRUTH_BGR, "missed": FN_BGR}
#: The legend's rows: colour and meaning.
LEGEND = ((TP_BGR, "TP: detection on an object"), (FP_BGR, "FP: detection on no object"),
          (DUPLICATE_BGR, "duplicate detection"), (GROUND_TRUTH_BGR, "ground truth, found"),
          (FN_BGR, "FN: ground truth, missed"), (UNSCORED_BGR, "not scored (warm-up, ignored)"))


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
    matches : DataFrame or None
        The detector's match table (:data:`omnibench.evaluation.api.MATCH_COLUMNS`), which colours
        boxes TP / FP / FN; None draws every detection green and every object yellow.
    """

    detections: pd.DataFrame
    tracks: pd.DataFrame | None
    image_size: tuple[int, int]
    periodic: bool
    matches: pd.DataFrame | None = None


@dataclass(frozen=True)
class FrameStatus:
    """What the evaluation decided in one frame, by detection index and by ground-truth index.

    Parameters
    ----------
    detections : mapping of int to str
        ``det`` -> ``tp``, ``fp``, ``duplicate`` or ``ignored``.
    ground_truth : mapping of int to str
        ``gt`` (the object's index in the frame's ground truth) -> ``matched``, ``missed`` or ``ignored``.
    """

    detections: Mapping[int, str]
    ground_truth: Mapping[int, str]


#: The status of a frame that was not scored (warm-up): every box grey.
UNSCORED = FrameStatus({}, {})


def load_overlay_tables(run: RunDirectory, entry: EvalJobEntry, tracker: str | None) -> OverlayTables:
    """The stored tables of one clip x detector (and tracker) of a run directory, with its match table."""
    image_size, periodic = run.image_size(entry)
    tracks = run.tracks(entry, tracker) if tracker is not None else None
    return OverlayTables(run.detections(entry), tracks, image_size, periodic, run.matches(entry))


def frame_statuses(matches: pd.DataFrame, frames: Collection[int] | None = None) -> dict[int, FrameStatus]:
    """The :class:`FrameStatus` of every scored frame of a match table (of those in ``frames`` when given)."""
    out: dict[int, FrameStatus] = {}
    rows = matches[matches["kind"].isin(["det", "gt"])]
    if frames is not None:
        rows = rows[rows["frame"].isin(list(frames))]
    for frame, part in rows.groupby("frame", sort=True):
        dets = part[part["kind"] == "det"]
        gts = part[part["kind"] == "gt"]
        out[int(frame)] = FrameStatus(
            {int(d): str(st) for d, st in zip(dets["det"], dets["status"], strict=True)},
            {int(g): str(st) for g, st in zip(gts["gt"], gts["status"], strict=True)})
    return out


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
                 periodic: bool, status: FrameStatus | None = None) -> np.ndarray:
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
    status : FrameStatus, optional
        The frame's statuses (:func:`frame_statuses`; :data:`UNSCORED` for a frame that was not
        scored): boxes are coloured TP / FP / FN. None: detections green, objects yellow.
    """
    out = frame.copy()
    width = out.shape[1] if periodic else None
    thick = max(1, round(out.shape[1] / 640))
    labels = LabelPlacer(out, 0.4 * thick, thick)
    for i, obj in enumerate(ground_truth):
        if obj.ignore and status is None:
            continue
        colour = GROUND_TRUTH_BGR if status is None else GROUND_TRUTH_STATUS_BGR.get(status.ground_truth.get(i, ""),
                                                                                    UNSCORED_BGR)
        b = obj.box.scaled(*gt_scale)
        _box(out, (b.x, b.y, b.w, b.h), colour, thick, width, obj.angle_deg)
        x = b.x % width if width is not None else b.x
        labels.draw(obj.cls, colour, (x, b.y + b.h + 2 * thick), (x, b.y - 2 * thick))
    dets = _columns(detections, ("x", "y", "w", "h", "cx", "cy", "det"))
    for x, y, w, h, cx, cy, det in dets:
        colour = DETECTION_BGR if status is None else DETECTION_STATUS_BGR.get(
            status.detections.get(int(det), ""), UNSCORED_BGR)
        _box(out, (x, y, w, h), colour, thick, width)
        cv2.circle(out, (round(cx), round(cy)), 2 + thick, CENTRE_BGR, -1, cv2.LINE_AA)
    if tracks is not None:
        for track_id, ex, ey, det in _columns(tracks, ("track_id", "est_x", "est_y", "det")):
            if det < 0:  # coasting: no detection this frame; a small grey cross, no id
                cv2.drawMarker(out, (round(ex), round(ey)), COASTING_BGR, cv2.MARKER_CROSS, 4 + 2 * thick, 1,
                               cv2.LINE_AA)
                continue
            cv2.drawMarker(out, (round(ex), round(ey)), ESTIMATE_BGR, cv2.MARKER_CROSS, 8 + 4 * thick, thick,
                           cv2.LINE_AA)
            x = ex % width if width is not None else ex
            labels.draw(str(int(track_id)), TRACK_ID_BGR, (x + 4 * thick, ey + 2 * thick),
                        (x + 4 * thick, ey - 4 * thick))
    return out


def draw_frame_number(image: np.ndarray, index: int) -> None:
    """Write ``frame <index>`` in the upper left corner of ``image`` (in place)."""
    scale = max(0.5, image.shape[1] / 1600)
    thick = max(1, round(scale * 2))
    org = (8, 8 + round(22 * scale))
    text = f"frame {index}"
    cv2.putText(image, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), thick + 2, cv2.LINE_AA)
    cv2.putText(image, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), thick, cv2.LINE_AA)


def draw_legend(image: np.ndarray) -> None:
    """Draw the colour legend (:data:`LEGEND`) in the lower left corner of ``image`` (in place)."""
    scale = max(0.35, image.shape[1] / 3200)
    thick = 1
    (_, text_h), base = cv2.getTextSize("Ag", cv2.FONT_HERSHEY_SIMPLEX, scale, thick)
    row = text_h + base + 4
    widths = [cv2.getTextSize(t, cv2.FONT_HERSHEY_SIMPLEX, scale, thick)[0][0] for _, t in LEGEND]
    box_w = row + 6 + max(widths) + 8
    box_h = row * len(LEGEND) + 6
    y0 = max(0, image.shape[0] - box_h - 6)
    x0 = 6
    panel = image[y0:y0 + box_h, x0:x0 + box_w]
    panel[:] = (panel.astype(np.uint16) * 2 // 5).astype(np.uint8)  # darken behind the legend
    for k, (colour, text) in enumerate(LEGEND):
        top = y0 + 3 + k * row
        cv2.rectangle(image, (x0 + 4, top + 2), (x0 + row, top + row - 2), colour, 2, cv2.LINE_8)
        cv2.putText(image, text, (x0 + row + 6, top + text_h + 1), cv2.FONT_HERSHEY_SIMPLEX, scale,
                    (255, 255, 255), thick, cv2.LINE_AA)


def render_video(clip: Clip, tables: OverlayTables, out: str | Path, start: int = 0, stop: int | None = None,
                 fps: float | None = None) -> Path:
    """Write the overlay of frames ``[start, stop)`` as a video, atomically, each frame with its number.

    A ``.webm`` file is VP8 (browsers play it); an ``.mp4`` file is ``mp4v``
    (:mod:`omnibench.reporting.video`).

    Parameters
    ----------
    clip : Clip
        The clip the job ran on (frames and ground truth).
    tables : OverlayTables
        The job's stored records.
    out : str or Path
        Output ``.webm`` or ``.mp4`` file.
    start, stop : int
        Frame range (``stop`` None = to the end of the clip).
    fps : float, optional
        Frame rate of the video (default: the clip's).

    Raises
    ------
    OmnibenchError
        Another file extension, an empty frame range, or a video the codec cannot open.
    """
    out = Path(out)
    fmt = format_of(out)
    stop = clip.info.num_frames if stop is None else min(stop, clip.info.num_frames)
    if not 0 <= start < stop:
        raise OmnibenchError(str(out), f"empty frame range [{start}, {stop}) for clip {clip.info.clip_id!r} "
                                       f"of {clip.info.num_frames} frames")
    rate = float(fps or clip.info.fps or 25.0)

    def write(tmp: Path) -> None:
        # the container is chosen from the file extension, so encode to a sibling of that extension first
        video = tmp.with_name(tmp.name + fmt.suffix)
        writer = open_writer(video, fmt, rate, tuple(tables.image_size), str(out))
        try:
            for index, image in _overlays(clip, tables, start, stop):
                draw_frame_number(image, index)
                draw_legend(image)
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
        draw_frame_number(small, index)
        images.append(small)
    draw_legend(images[-1])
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
    dets = _by_frame(tables.detections, start, stop, only)
    tracks = _by_frame(tables.tracks, start, stop, only) if tables.tracks is not None else {}
    empty_d = tables.detections.iloc[0:0]
    empty_t = tables.tracks.iloc[0:0] if tables.tracks is not None else None
    statuses = frame_statuses(tables.matches, only) if tables.matches is not None else None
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
                                  clip.objects(index), scale, tables.periodic,
                                  None if statuses is None else statuses.get(index, UNSCORED))


def _by_frame(table: pd.DataFrame, start: int, stop: int, only: Collection[int] | None = None) -> Mapping[int, pd.DataFrame]:
    part = table[(table["frame"] >= start) & (table["frame"] < stop)]
    if only is not None:
        part = part[part["frame"].isin(list(only))]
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


def _copies(x: float, w: float, width: int | None) -> tuple[float, ...]:
    """Shifts at which a box (``x`` wrapped) is drawn: itself, plus one period left when it crosses the seam."""
    if width is None:
        return (0.0,)
    return (0.0, -float(width)) if x + w > width else (0.0,)
