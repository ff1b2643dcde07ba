"""Per-frame records: the tables a job writes and evaluation reads.

A job (one clip through one detector, optionally one tracker) streams frames and
appends one row per detection, per live track and per timed stage. The tables are
stored as Parquet in the run directory; their columns are fixed here so that the
runner, evaluation, reporting and notebooks agree on them.

Track ids are ``int64`` (exact for every id a reader accepts, :mod:`omnibench.clips.limits`).
Coordinates are in the detector's image (``image_w`` x ``image_h``); ``periodic`` says
whether x wraps at ``image_w``. Frame indices are 0-based.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from omnibench.detectors.base import DetectorOutput
from omnibench.trackers.base import TrackState

DETECTION_COLUMNS: dict[str, str] = {
    "frame": "int32", "det": "int32",
    "x": "float32", "y": "float32", "w": "float32", "h": "float32",
    "cx": "float32", "cy": "float32", "bx": "float32", "by": "float32",
    "contour_length": "int32", "area": "float32", "score": "float32",
}
TRACK_COLUMNS: dict[str, str] = {
    "frame": "int32", "track_id": "int64",
    "pred_x": "float32", "pred_y": "float32", "est_x": "float32", "est_y": "float32",
    "vx": "float32", "vy": "float32", "det": "int32",
    "var_x": "float32", "cov_xy": "float32", "var_y": "float32",
    "age": "int32", "misses": "int32",
    "x": "float32", "y": "float32", "w": "float32", "h": "float32",
}
TIMING_COLUMNS: dict[str, str] = {"frame": "int32", "stage": "string", "ms": "float64", "shared_by": "int32"}
#: ``shared_by`` of a stage timed for this job alone. A larger value: the stage ran once for that many jobs of one
#: pass over the clip (a shared front end or foreground) and every one of their tables holds this same measurement
#: (``docs/internals.md``, Runner; ``docs/metrics.md``, timing).
UNSHARED = 1


#: Rows kept as Python tuples before they are packed into a typed table chunk.
_CHUNK_ROWS = 20_000


@dataclass
class _Table:
    """Rows of one table: recent rows as tuples, older ones packed into typed DataFrame chunks.

    Packing keeps a job's memory nearly flat in clip length (a few bytes per number in
    the chunks instead of a Python object per number).
    """

    columns: dict[str, str]
    rows: list[tuple] = field(default_factory=list)
    chunks: list[pd.DataFrame] = field(default_factory=list)

    def append(self, row: tuple) -> None:
        self.rows.append(row)
        if len(self.rows) >= _CHUNK_ROWS:
            self.chunks.append(_frame(self.rows, self.columns))
            self.rows = []

    def frame(self) -> pd.DataFrame:
        parts = [*self.chunks, _frame(self.rows, self.columns)]
        return pd.concat(parts, ignore_index=True) if len(parts) > 1 else parts[0]


@dataclass
class JobRecorder:
    """Collects the rows of one job frame by frame (a few numbers per object, never pixels)."""

    detections: _Table = field(default_factory=lambda: _Table(DETECTION_COLUMNS))
    tracks: _Table = field(default_factory=lambda: _Table(TRACK_COLUMNS))
    timings: _Table = field(default_factory=lambda: _Table(TIMING_COLUMNS))

    def add_detections(self, out: DetectorOutput, shared_by: Mapping[str, int] | None = None) -> None:
        """Append the detections and stage times of one detector output.

        ``shared_by`` gives, per stage, the number of jobs whose tables hold the same measurement
        (stages it does not name: :data:`UNSHARED`).
        """
        shared_by = shared_by or {}
        f = out.frame_index
        for i, d in enumerate(out.detections):
            b = d.box
            self.detections.append(
                (f, i, b.x, b.y, b.w, b.h, d.centre[0], d.centre[1], d.bottom_centre[0], d.bottom_centre[1],
                 d.contour_length, d.area, d.score)
            )
        for stage, ms in out.stage_ms.items():
            self.timings.append((f, stage, float(ms), int(shared_by.get(stage, UNSHARED))))

    def add_tracks(self, frame_index: int, states: Iterable[TrackState], tracking_ms: float | None = None) -> None:
        """Append the live tracks of one frame (and the tracker's time, as stage ``tracking``)."""
        nan = math.nan
        for s in states:
            px, py = s.predicted if s.predicted is not None else (nan, nan)
            b = s.box
            self.tracks.append(
                (frame_index, s.track_id, px, py, s.estimated[0], s.estimated[1], s.velocity[0], s.velocity[1],
                 -1 if s.detection_index is None else s.detection_index, *s.covariance, s.age, s.misses,
                 *(b.as_tuple() if b is not None else (nan, nan, nan, nan)))
            )
        if tracking_ms is not None:
            self.timings.append((frame_index, "tracking", float(tracking_ms), UNSHARED))

    def detection_table(self) -> pd.DataFrame:
        """The detections as a typed DataFrame (columns :data:`DETECTION_COLUMNS`)."""
        return self.detections.frame()

    def track_table(self) -> pd.DataFrame:
        """The tracks as a typed DataFrame (columns :data:`TRACK_COLUMNS`)."""
        return self.tracks.frame()

    def timing_table(self) -> pd.DataFrame:
        """The stage times as a typed DataFrame (columns :data:`TIMING_COLUMNS`)."""
        return self.timings.frame()


def _frame(rows: list[tuple], columns: dict[str, str]) -> pd.DataFrame:
    if rows:
        df = pd.DataFrame.from_records(rows, columns=list(columns))
    else:
        df = pd.DataFrame({c: np.array([], dtype=object) for c in columns})
    return df.astype(columns)
