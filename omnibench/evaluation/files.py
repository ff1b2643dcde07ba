"""Scoring result files against annotations without a config (``omnibench evaluate``).

Prediction files are MOTChallenge tracker results (``frame, id, x, y, w, h, conf, ...``,
read by ``omnibench.clips.formats.mot.read_mot_results``); each row becomes a detection
located at its box centre and, when rows carry ids, a track whose estimate is that
centre. Ground truth is any clip :func:`omnibench.clips.loader.open_clip` reads, or, when
the image size is given, a bare MOTChallenge ``gt.txt`` without its frames.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from omnibench.clips.choices import Projection
from omnibench.clips.classes import ClassMap
from omnibench.clips.formats.mot import MOT_DEFAULT_LABELS, read_mot_ground_truth, read_mot_results
from omnibench.clips.groundtruth import outside_image
from omnibench.clips.model import Clip, ClipInfo
from omnibench.errors import OmnibenchError
from omnibench.records import DETECTION_COLUMNS, TIMING_COLUMNS, TRACK_COLUMNS

#: The record columns of a result file's detections and tracks, with the box, centre and area as float64: the
#: numbers read from the file stay exact, so IoUs (HOTA's similarities among them) are those of the file's values
#: (a run's own records hold float32; ``docs/metrics.md``, omnibench evaluate).
DETECTION_TYPES: dict[str, str] = {**DETECTION_COLUMNS, **dict.fromkeys(("x", "y", "w", "h", "cx", "cy", "bx", "by",
                                                                        "area", "score"), "float64")}
TRACK_TYPES: dict[str, str] = {**TRACK_COLUMNS, **dict.fromkeys(("est_x", "est_y", "x", "y", "w", "h"), "float64")}


def annotations_only_clip(gt_file: str | Path, *, size: tuple[int, int], projection: Projection, fps: float,
                          exhaustive: bool, num_frames: int | None = None) -> Clip:
    """A clip from a MOTChallenge ground-truth text file alone (no frames needed).

    Parameters
    ----------
    gt_file : str or Path
        ``gt.txt`` (``frame, id, x, y, w, h[, flag, class, visibility]``).
    size : tuple of int
        ``(width, height)`` of the annotated images.
    projection : {"dual_fisheye", "equirect", "perspective"}
        Geometry (``equirect`` makes x periodic).
    fps : float
        Frame rate.
    exhaustive : bool
        Whether every mover is annotated.
    num_frames : int, optional
        Sequence length (default: the last annotated frame + 1).
    """
    path = Path(gt_file)
    if not path.is_file():
        raise OmnibenchError(str(path), "ground-truth file not found")
    periodic = size[0] if projection in ("dual_fisheye", "equirect") else None
    gt, has_ids, warnings = read_mot_ground_truth(path, ClassMap(MOT_DEFAULT_LABELS, "MOTChallenge class codes"),
                                        num_frames, periodic, size)
    frames = num_frames if num_frames is not None else (max(gt) + 1 if gt else 0)
    info = ClipInfo(clip_id=path.parent.parent.name if path.parent.name == "gt" else path.stem, fps=fps,
                    frame_size=size, num_frames=frames, projection=projection, exhaustive=exhaustive,
                    has_track_ids=has_ids, source=str(path))
    return Clip(info=info, open_frames=lambda: iter(()), ground_truth=gt, warnings=warnings)


def is_bare_mot_text(gt: str | Path, format: str | None) -> bool:
    """Whether ``gt`` is a MOTChallenge text file with no ``seqinfo.ini`` beside it (read by
    :func:`annotations_only_clip`; every other annotation is read by its format's reader without frames)."""
    path = Path(gt)
    if format not in (None, "mot") or path.is_dir() or (format is None and path.suffix.lower() != ".txt"):
        return False
    folder = path.parent.parent if path.parent.name == "gt" else path.parent
    return not (folder / "seqinfo.ini").is_file()


def _check_rows(res: pd.DataFrame, pred_file: str | Path, image_size: tuple[int, int], periodic: bool,
                num_frames: int) -> None:
    late = res["frame"].to_numpy() >= num_frames
    if late.any():
        frames = res["frame"].to_numpy()[late] + 1
        raise OmnibenchError(str(pred_file), f"{int(late.sum())} rows are past the clip's last frame {num_frames} "
                             f"(frames {int(frames.min())}..{int(frames.max())}, 1-based): they cannot be scored; "
                             "give the ground truth's full length (seqinfo.ini seqLength) or cut the file")
    x, y, w, h = (res[c].to_numpy(float) for c in ("x", "y", "w", "h"))
    out = outside_image(x, y, w, h, image_size, periodic)
    if out.any():
        first = res.iloc[int(np.flatnonzero(out)[0])]
        raise OmnibenchError(str(pred_file), f"{int(out.sum())} boxes lie entirely outside the {image_size[0]}x"
                             f"{image_size[1]} image (first: frame {int(first['frame']) + 1}, box "
                             f"{first['x']:g},{first['y']:g},{first['w']:g},{first['h']:g})")


def prediction_tables(pred_file: str | Path, image_size: tuple[int, int], periodic: bool, num_frames: int
                      ) -> tuple[pd.DataFrame, pd.DataFrame | None, pd.DataFrame]:
    """Detection, track (None without ids) and (empty) timing tables from a MOT result file.

    Boxes are put in the periodic convention (``0 <= x < W``) when ``periodic``; centres
    are box centres, x wrapped likewise. Rows are never dropped quietly: a row past the
    clip's last frame, or a box entirely outside the image, is refused (it would otherwise
    be scored as nothing, neither a match nor a false positive).

    Raises
    ------
    OmnibenchError
        For a malformed file, a row past the clip's ``num_frames``, a box outside the image,
        a mix of rows with and without ids, or an id repeated in one frame.
    """
    res = read_mot_results(pred_file).sort_values(["frame", "track_id"], kind="stable").reset_index(drop=True)
    _check_rows(res, pred_file, image_size, periodic, num_frames)
    x, y, w, h = (res[c].to_numpy(float) for c in ("x", "y", "w", "h"))
    cx = x + w / 2.0
    if periodic:
        x, cx = np.mod(x, image_size[0]), np.mod(cx, image_size[0])
    det_index = res.groupby("frame").cumcount().to_numpy()
    dets = pd.DataFrame({
        "frame": res["frame"], "det": det_index, "x": x, "y": y, "w": w, "h": h, "cx": cx, "cy": y + h / 2.0,
        "bx": cx, "by": y + h, "contour_length": 0, "area": w * h, "score": res["conf"],
    }).astype(DETECTION_TYPES)
    timings = pd.DataFrame({c: pd.Series(dtype=t) for c, t in TIMING_COLUMNS.items()})
    ids = res["track_id"].to_numpy()
    if (ids < 0).all():
        return dets, None, timings
    if (ids < 0).any():
        raise OmnibenchError(str(pred_file), "some rows have id -1 and others an id: use one or the other")
    dup = res.duplicated(["frame", "track_id"]).to_numpy()
    if dup.any():
        first = int(np.flatnonzero(dup)[0])
        raise OmnibenchError(str(pred_file), f"track id {int(ids[first])} appears twice in frame "
                             f"{int(res['frame'].iloc[first]) + 1}")
    tracks = pd.DataFrame({
        "frame": res["frame"], "track_id": ids, "pred_x": np.nan, "pred_y": np.nan, "est_x": cx,
        "est_y": y + h / 2.0, "vx": 0.0, "vy": 0.0, "det": det_index, "var_x": np.nan, "cov_xy": np.nan,
        "var_y": np.nan, "age": 0, "misses": 0, "x": x, "y": y, "w": w, "h": h,
    }).astype(TRACK_TYPES)
    return dets, tracks, timings
