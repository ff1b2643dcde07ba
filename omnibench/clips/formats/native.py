"""The native omnibench annotation file (``*.omnibench.json``), read and write.

Schema (version :data:`SCHEMA_VERSION`, documented in ``docs/formats.md``)::

    {
      "format": "omnibench-clip",
      "schema_version": 1,
      "info": {"clip_id": ..., "fps": ..., "frame_size": [W, H], "num_frames": N,
               "projection": ..., "camera": {...}, "reference_size": [W, H] | null,
               "evaluated_frames": [start, stop] | null, "exhaustive": true,
               "has_track_ids": true, "source": ...},
      "frames": "frames.mkv",            # video file or image folder, relative to this file
      "frame_pattern": null,             # optional glob / printf pattern for an image folder
      "labels": "labels" | null,         # folder of CDnet-coded PNGs, 000000.png = frame 0
      "roi": "roi.png" | null,           # region-of-interest mask, reference size
      "objects": {"columns": ["frame", "track_id", "cls", "x", "y", "w", "h", ...],
                  "rows": [[0, 1, "vehicle", 10.5, 20.0, 30.0, 15.0, ...], ...]},
      "frame_conditions": {"window_frames": 10, "threshold": 0.02,     # optional
                           "columns": ["frame", "light_change", "lighting_event"],
                           "rows": [[0, 0.0, false], ...]}           # one row per frame
    }

One object per row (0-based frame), columns named once: compact for long clips. Above
:data:`PARQUET_ROWS` rows (or when asked) the rows go to a Parquet sidecar instead and
``objects`` holds ``{"columns": [...], "parquet": "<name>.objects.parquet", "count": n}``.
Optional columns absent from ``columns`` take their defaults. Reading keeps annotations in
memory, never frames: frames are streamed by :mod:`omnibench.clips.sources` and label masks
read per frame (``docs/formats.md``; ``docs/internals.md`` "Clips").
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from omnibench import storage
from omnibench.camera.seam import Box
from omnibench.clips.formats.object_table import objects_from_columns
from omnibench.clips.formats.options import ReadOptions, assemble_clip, check_frames, frameless_size, relative_path
from omnibench.clips.formats.paths import PathRule
from omnibench.clips.formats.suffixes import NATIVE_SUFFIX
from omnibench.clips.groundtruth import GroundTruthBuilder
from omnibench.clips.labels import LabelFolder, check_size, read_gray
from omnibench.clips.model import IGNORE_RULES, Clip, ClipInfo, ClipInput, FrameConditions, GroundTruthObject
from omnibench.clips.sources import AnnotationOnlySource, FrameSource, open_source
from omnibench.errors import OmnibenchError

FORMAT_NAME = "omnibench-clip"
SCHEMA_VERSION = 1
SUFFIX = NATIVE_SUFFIX
PARQUET_ROWS = 200_000
REQUIRED_COLUMNS: tuple[str, ...] = ("frame", "track_id", "cls", "x", "y", "w", "h")
OPTIONAL_COLUMNS: dict[str, Any] = {
    "distance_m": None, "ground_x": None, "ground_z": None, "visibility": 1.0, "group_id": None,
    "ignore": False, "subclass": None, "full_x": None, "full_y": None, "full_w": None, "full_h": None,
    "velocity_x": None, "velocity_z": None, "moving": None, "waiting_s": None, "ignore_rule": "region",
    "angle_deg": 0.0,
}
CONDITION_COLUMNS: tuple[str, ...] = ("frame", "light_change", "lighting_event")
_DECIMALS = 4  # box coordinates are stored to 1e-4 px


def write_native(path: str | Path, info: ClipInfo, ground_truth: Mapping[int, Iterable[GroundTruthObject]], *,
                 frames: str | Path, labels: str | Path | None = None, roi: str | Path | np.ndarray | None = None,
                 frame_pattern: str | None = None, parquet: bool | None = None,
                 frame_conditions: FrameConditions | None = None) -> Path:
    """Write a native annotation file (atomically).

    Parameters
    ----------
    path : str or Path
        The annotation file, conventionally ``DIR/clip.omnibench.json``.
    info : ClipInfo
        The clip description.
    ground_truth : mapping of int to iterable of GroundTruthObject
        Objects per 0-based frame.
    frames : str or Path
        Video file or image folder; stored relative to the annotation file's folder.
    labels : str or Path, optional
        Folder of CDnet-coded label PNGs (``000000.png`` = frame 0).
    roi : str, Path or ndarray, optional
        ROI image file, or a mask array written as ``<stem>.roi.png`` next to ``path``.
    frame_pattern : str, optional
        Glob or printf pattern selecting the frame images of an image folder.
    parquet : bool, optional
        Put the object rows in a Parquet sidecar; default: only above :data:`PARQUET_ROWS` rows.
    frame_conditions : FrameConditions, optional
        Per-frame lighting record (synthetic clips), one row per frame of ``info``.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    base = path.parent
    stem = path.name.removesuffix(SUFFIX).removesuffix(".json")
    rows = [_row(frame, obj) for frame in sorted(ground_truth) for obj in ground_truth[frame]]
    columns = list(REQUIRED_COLUMNS) + [c for i, c in enumerate(OPTIONAL_COLUMNS, start=len(REQUIRED_COLUMNS))
                                        if any(r[i] != OPTIONAL_COLUMNS[c] for r in rows)]
    keep = [i for i, c in enumerate(_ALL_COLUMNS) if c in columns]
    rows = [[r[i] for i in keep] for r in rows]
    if isinstance(roi, np.ndarray):
        import cv2  # only writing an ROI mask needs OpenCV

        ok, png = cv2.imencode(".png", roi.astype(np.uint8))
        if not ok:
            raise OmnibenchError(str(path), "cannot encode the ROI mask as PNG")
        roi = storage.write_bytes(base / f"{stem}.roi.png", png.tobytes())
    doc: dict[str, Any] = {
        "format": FORMAT_NAME,
        "schema_version": SCHEMA_VERSION,
        "info": _info_to_json(info),
        "frames": relative_path(frames, base),
        "frame_pattern": frame_pattern,
        "labels": relative_path(labels, base) if labels is not None else None,
        "roi": relative_path(roi, base) if roi is not None else None,
    }
    if parquet or (parquet is None and len(rows) > PARQUET_ROWS):
        sidecar = f"{stem}.objects.parquet"
        table = pd.DataFrame.from_records(rows, columns=columns)
        k = columns.index("track_id")  # nullable 64-bit integers: a float column would round ids past 2**53
        table["track_id"] = pd.array([r[k] for r in rows], dtype="Int64")
        storage.write_parquet(base / sidecar, table)
        doc["objects"] = {"columns": columns, "parquet": sidecar, "count": len(rows)}
    else:
        doc["objects"] = {"columns": columns, "rows": rows}
    if frame_conditions is not None:
        if len(frame_conditions) != info.num_frames:
            raise ValueError(f"frame conditions hold {len(frame_conditions)} frames, the clip {info.num_frames}")
        doc["frame_conditions"] = _conditions_to_json(frame_conditions)
    return storage.write_text(path, _dump(doc))


def read_native(path: str | Path, options: ReadOptions | None = None) -> Clip:
    """Read a native annotation file into a :class:`Clip` (frames streamed, masks lazy).

    Parameters
    ----------
    path : str or Path
        The annotation file.
    options : ReadOptions, optional
        Only its ``paths`` is used: where the ``frames``, ``labels``, ``roi`` and Parquet sidecar it names may
        lie (default: its own folder and the data root; :mod:`omnibench.clips.formats.paths`).

    Raises
    ------
    OmnibenchError
        For malformed JSON (with line), an unknown or newer schema version, a missing
        key, missing frames, a frame count or size mismatch between the frames and the
        annotation, an invalid object row (``objects.rows[k]``, with its frame), or a path outside
        where it may lie.
    """
    path = Path(path)
    options = options or ReadOptions()
    rule = options.paths
    doc = storage.read_json(path, "annotation file")
    info = _checked_info(doc, path)
    labels = None
    if options.without_frames is not None:
        source: FrameSource = AnnotationOnlySource.numbered(
            info.num_frames, frameless_size(options, info.frame_size, f"{path}: info.frame_size"), info.fps, str(path))
    else:
        source = open_source(_named(doc, "frames", path, rule), doc.get("frame_pattern"), info.fps)
    if doc.get("labels") and options.without_frames is None:
        labels = LabelFolder(_named(doc, "labels", path, rule), info.ref_size, info.num_frames)
    roi = None
    inputs: list[ClipInput] = []
    if doc.get("roi"):
        roi_path = _named(doc, "roi", path, rule)
        roi = read_gray(roi_path, str(roi_path), "ROI mask")
        check_size(roi, info.ref_size, str(roi_path), "ROI mask")
        inputs.append(ClipInput("ROI image", roi_path))
    objects = _key(doc, "objects", path, dict)
    parquet = _named(objects, "parquet", path, rule, prefix="objects.") if "parquet" in objects else None
    ground_truth = _read_objects(objects, path, info)
    if parquet is not None:
        inputs.append(ClipInput("annotation", parquet))
    conditions = _conditions_from_json(doc["frame_conditions"], path, info) \
        if doc.get("frame_conditions") is not None else None
    return assemble_clip(info, source, path, ground_truth, label_mask=labels, roi=roi, frame_conditions=conditions,
                         inputs=inputs)


def read_native_frames(path: str | Path, options: ReadOptions | None = None) -> Clip:
    """The info and frames of a native clip, without its annotation: ground truth, labels and ROI are not read.

    Only the head of the file is parsed (the keys up to ``frames`` and ``frame_pattern``, which
    :func:`write_native` writes before the object rows), so a clip of many rows opens in about a millisecond;
    the info, the frames and their checks (frame count and size, where the frames may lie) are those of
    :func:`read_native`, whose clip differs only in carrying the annotation. Used where only the frames and the
    camera are wanted (the report's failure-case crops and clip facts, ``docs/gallery.md``).

    Raises
    ------
    OmnibenchError
        As :func:`read_native` for the head and the frames (a defect further on in the file is not seen).
    """
    path = Path(path)
    rule = (options or ReadOptions()).paths
    doc = _head(path, ("format", "schema_version", "info", "frames", "frame_pattern"))
    info = _checked_info(doc, path)
    source = open_source(_named(doc, "frames", path, rule), doc.get("frame_pattern"), info.fps)
    check_frames(info, source, path)
    return Clip(info=info, open_frames=source)


def _checked_info(doc: Any, path: Path) -> ClipInfo:
    """The clip info of a parsed annotation file, after checking its format and schema version."""
    if not isinstance(doc, dict) or doc.get("format") != FORMAT_NAME:
        raise OmnibenchError(str(path), f"not an omnibench annotation file (expected \"format\": \"{FORMAT_NAME}\")")
    version = doc.get("schema_version")
    if not isinstance(version, int) or version < 1 or version > SCHEMA_VERSION:
        raise OmnibenchError(f"{path}: schema_version",
                             f"unsupported schema version {version!r} (this omnibench reads 1..{SCHEMA_VERSION})")
    info = _info_from_json(_key(doc, "info", path, dict), path)
    return info if info.source else replace(info, source=str(path))


_DECODER = json.JSONDecoder()


def _skip(text: str, at: int) -> int:
    """The first position from ``at`` that is not JSON white space."""
    while text[at:at + 1] in (" ", "\t", "\n", "\r"):
        at += 1
    return at


def _head(path: Path, keys: tuple[str, ...]) -> Any:
    """The top-level members of the JSON object in ``path`` up to the first point where all of ``keys`` are read
    (all of them when some is missing); the values are those ``json.loads`` gives. Anything that is not a
    well-formed head of an object is parsed in full, so the error is :func:`storage.read_json`'s."""
    text = storage.read_text(path, "annotation file")
    out: dict[str, Any] = {}
    try:
        at = _skip(text, 0)
        if text[at:at + 1] != "{":
            raise ValueError("not an object")
        at = _skip(text, at + 1)
        while text[at:at + 1] != "}":
            key, at = _DECODER.raw_decode(text, at)
            at = _skip(text, at)
            if not isinstance(key, str) or text[at:at + 1] != ":":
                raise ValueError("not a member")
            out[key], at = _DECODER.raw_decode(text, _skip(text, at + 1))
            if all(k in out for k in keys):
                return out
            at = _skip(text, at)
            if text[at:at + 1] == ",":
                at = _skip(text, at + 1)
                if text[at:at + 1] == "}":
                    raise ValueError("a comma before the end")
            elif text[at:at + 1] != "}":
                raise ValueError("no comma")
        if text[_skip(text, at + 1):]:
            raise ValueError("extra data")
        return out
    except ValueError:
        return storage.read_json(path, "annotation file")


def _named(doc: dict, key: str, path: Path, rule: PathRule, prefix: str = "") -> Path:
    """The file or folder ``doc[key]`` names, relative to the annotation's folder, where ``rule`` lets it lie."""
    value = _key(doc, key, path, str, prefix=prefix)
    return rule.check(path.parent / value, f"{path}: {prefix}{key}", base=path.parent)


_ALL_COLUMNS: tuple[str, ...] = REQUIRED_COLUMNS + tuple(OPTIONAL_COLUMNS)


def _row(frame: int, o: GroundTruthObject) -> list[Any]:
    gx, gz = o.ground_xy if o.ground_xy is not None else (None, None)
    fb = o.full_box.as_tuple() if o.full_box is not None else (None, None, None, None)
    vx, vz = o.ground_velocity if o.ground_velocity is not None else (None, None)
    return [int(frame), o.track_id, o.cls, *(_num(v) for v in o.box.as_tuple()),
            _num(o.distance_m), _num(gx), _num(gz), float(o.visibility), o.group_id, bool(o.ignore), o.subclass,
            *(_num(v) for v in fb), _num(vx), _num(vz), None if o.moving is None else bool(o.moving),
            _num(o.waiting_s), o.ignore_rule, _num(o.angle_deg)]


def _num(v: float | None) -> float | None:
    if v is None:
        return None
    return round(float(v), _DECIMALS)


def _read_objects(objects: dict, path: Path, info: ClipInfo) -> dict[int, tuple[GroundTruthObject, ...]]:
    columns = objects.get("columns")
    if not isinstance(columns, list) or any(c not in _ALL_COLUMNS for c in columns) or \
            any(c not in columns for c in REQUIRED_COLUMNS):
        raise OmnibenchError(f"{path}: objects.columns",
                             f"must list {', '.join(REQUIRED_COLUMNS)} and optionally {', '.join(OPTIONAL_COLUMNS)}")
    if "parquet" in objects:
        table_path = path.parent / str(objects["parquet"])
        if not table_path.is_file():
            raise OmnibenchError(f"{path}: objects.parquet", f"sidecar not found: {table_path}")
        try:
            table = pq.read_table(table_path, columns=columns)
        except Exception as exc:  # pyarrow raises several types for corrupt files
            raise OmnibenchError(str(table_path), f"cannot read Parquet sidecar: {exc}") from None
        data = {c: _column(table.column(c)) for c in columns}  # nulls become NaN (numbers) or None
        row_key = f"{table_path}: row"
    else:
        rows = _key(objects, "rows", path, list, prefix="objects.")
        row_key = f"{path}: objects.rows"
        try:
            data = dict(zip(columns, zip(*rows, strict=True), strict=True)) if rows else {c: () for c in columns}
        except (TypeError, ValueError):  # a row that is not a list, or of another length: name it
            k = next(k for k, r in enumerate(rows) if type(r) is not list or len(r) != len(columns))
            raise OmnibenchError(f"{row_key}[{k}]", f"a row must be a list of {len(columns)} values "
                                 f"({', '.join(columns)})") from None
    periodic_width = info.ref_size[0] if info.periodic else None
    fast = objects_from_columns(data, OPTIONAL_COLUMNS, info.num_frames, periodic_width)
    if fast is not None:
        return fast
    return _checked_rows(data, columns, row_key, info.num_frames, periodic_width)


def _column(column: Any) -> np.ndarray:
    """A Parquet column as numpy (nulls: NaN or None); an integer column with nulls and values past ``2**53``
    holds Python ints and None, as a float one would round them (track ids stay exact)."""
    if pa.types.is_integer(column.type) and column.null_count:
        top = pc.max(column).as_py()
        if top is not None and top >= 2**53:
            return np.asarray(column.to_pylist(), dtype=object)
    return column.to_numpy()


def _checked_rows(data: dict[str, Any], columns: list[str], row_key: str, num_frames: int,
                  periodic_width: float | None) -> dict[int, tuple[GroundTruthObject, ...]]:
    """Row-by-row reading that names the first invalid row (the slow path of :func:`_read_objects`)."""
    index = {c: i for i, c in enumerate(columns)}
    builder = GroundTruthBuilder(num_frames, periodic_width)
    for k, r in enumerate(zip(*(data[c] for c in columns), strict=True)):
        where = f"{row_key}[{k}]"
        values = [None if c not in ("x", "y", "w", "h") and isinstance(v, float) and math.isnan(v) else v
                  for c, v in zip(columns, r, strict=True)]  # Parquet nulls arrive as NaN
        try:
            frame, obj = _object(values, index)
        except (TypeError, ValueError) as exc:
            raise OmnibenchError(where, f"bad value in row: {exc}") from None
        builder.add(frame, obj, f"{where} (frame {frame + 1})")
    return builder.build()


def _object(r: list[Any], index: dict[str, int]) -> tuple[int, GroundTruthObject]:
    def get(name: str) -> Any:
        i = index.get(name)
        return OPTIONAL_COLUMNS[name] if i is None else r[i]

    frame = _int(r[index["frame"]], "frame")
    track = r[index["track_id"]]
    box = Box(*(_float(r[index[c]], c) for c in ("x", "y", "w", "h")))
    gx, gz = get("ground_x"), get("ground_z")
    vx, vz = get("velocity_x"), get("velocity_z")
    full = [get(c) for c in ("full_x", "full_y", "full_w", "full_h")]
    group = get("group_id")
    obj = GroundTruthObject(
        track_id=None if track is None else _int(track, "track_id"),
        cls=str(r[index["cls"]]),
        box=box,
        distance_m=None if get("distance_m") is None else _float(get("distance_m"), "distance_m"),
        ground_xy=None if gx is None or gz is None else (_float(gx, "ground_x"), _float(gz, "ground_z")),
        visibility=_float(get("visibility"), "visibility"),
        group_id=None if group is None else _int(group, "group_id"),
        ignore=bool(get("ignore")),
        subclass=None if get("subclass") is None else str(get("subclass")),
        full_box=None if any(v is None for v in full) else Box(*(_float(v, "full box") for v in full)),
        ground_velocity=None if vx is None or vz is None else (_float(vx, "velocity_x"), _float(vz, "velocity_z")),
        moving=None if get("moving") is None else _bool(get("moving"), "moving"),
        waiting_s=None if get("waiting_s") is None else _float(get("waiting_s"), "waiting_s"),
        ignore_rule=_rule(get("ignore_rule")),
        angle_deg=_float(get("angle_deg"), "angle_deg"),
    )
    return frame, obj


def _rule(v: Any) -> str:
    if v not in IGNORE_RULES:
        raise ValueError(f"ignore_rule must be one of {', '.join(IGNORE_RULES)} (got {v!r})")
    return v


def _int(v: Any, name: str) -> int:
    if isinstance(v, bool) or not float(v).is_integer():
        raise ValueError(f"{name} must be an integer (got {v!r})")
    return int(v)


def _float(v: Any, name: str) -> float:
    if v is None or isinstance(v, bool | str):
        raise ValueError(f"{name} must be a number (got {v!r})")
    return float(v)


def _bool(v: Any, name: str) -> bool:
    if isinstance(v, bool | np.bool_) or (isinstance(v, int | float) and v in (0, 1)):
        return bool(v)
    raise ValueError(f"{name} must be true or false (got {v!r})")


def _conditions_to_json(c: FrameConditions) -> dict[str, Any]:
    rows = [[k, _num(v), bool(e)] for k, (v, e) in enumerate(zip(c.light_change.tolist(), c.lighting_event.tolist(),
                                                                  strict=True))]
    return {"window_frames": int(c.window_frames), "threshold": float(c.threshold),
            "columns": list(CONDITION_COLUMNS), "rows": rows}


def _conditions_from_json(d: Any, path: Path, info: ClipInfo) -> FrameConditions:
    """The ``frame_conditions`` table: one row per frame, in frame order."""
    where = f"{path}: frame_conditions"
    if not isinstance(d, dict):
        raise OmnibenchError(where, "must be an object with window_frames, threshold, columns and rows")
    window, threshold = d.get("window_frames"), d.get("threshold")
    if not isinstance(window, int) or isinstance(window, bool) or window < 1:
        raise OmnibenchError(f"{where}.window_frames", f"must be a positive integer, got {window!r}")
    if not isinstance(threshold, int | float) or isinstance(threshold, bool) or not threshold >= 0:
        raise OmnibenchError(f"{where}.threshold", f"must be a non-negative number, got {threshold!r}")
    if d.get("columns") != list(CONDITION_COLUMNS):
        raise OmnibenchError(f"{where}.columns", f"must be {list(CONDITION_COLUMNS)}")
    rows = d.get("rows")
    if not isinstance(rows, list) or len(rows) != info.num_frames:
        n = len(rows) if isinstance(rows, list) else "no"
        raise OmnibenchError(f"{where}.rows", f"must hold one row per frame ({info.num_frames}), got {n}")
    change = np.empty(len(rows))
    event = np.empty(len(rows), bool)
    for k, r in enumerate(rows):
        ok = (type(r) is list and len(r) == 3 and r[0] == k and not isinstance(r[0], bool)
              and isinstance(r[1], int | float) and not isinstance(r[1], bool) and math.isfinite(r[1]) and r[1] >= 0
              and isinstance(r[2], bool))
        if not ok:
            raise OmnibenchError(f"{where}.rows[{k}]", f"expected [{k}, light change >= 0, true|false], got {r!r}")
        change[k], event[k] = r[1], r[2]
    return FrameConditions(change, event, window, float(threshold))


def _info_to_json(info: ClipInfo) -> dict[str, Any]:
    return {
        "clip_id": info.clip_id, "fps": float(info.fps), "frame_size": list(info.frame_size),
        "num_frames": int(info.num_frames), "projection": info.projection, "camera": _plain(info.camera),
        "reference_size": list(info.reference_size) if info.reference_size else None,
        "evaluated_frames": list(info.evaluated_frames) if info.evaluated_frames else None,
        "exhaustive": bool(info.exhaustive), "has_track_ids": bool(info.has_track_ids), "source": info.source,
    }


def _info_from_json(d: dict, path: Path) -> ClipInfo:
    where = f"{path}: info"
    try:
        info = ClipInfo(
            clip_id=str(_key(d, "clip_id", path, str, prefix="info.")),
            fps=float(_key(d, "fps", path, (int, float), prefix="info.")),
            frame_size=_pair(_key(d, "frame_size", path, list, prefix="info."), f"{where}.frame_size"),
            num_frames=int(_key(d, "num_frames", path, int, prefix="info.")),
            projection=_key(d, "projection", path, str, prefix="info."),
            camera=dict(d.get("camera") or {}),
            reference_size=_pair(d["reference_size"], f"{where}.reference_size") if d.get("reference_size") else None,
            evaluated_frames=_pair(d["evaluated_frames"], f"{where}.evaluated_frames")
            if d.get("evaluated_frames") else None,
            exhaustive=bool(d.get("exhaustive", True)),
            has_track_ids=bool(d.get("has_track_ids", True)),
            source=str(d.get("source") or ""),
        )
    except (TypeError, ValueError) as exc:
        raise OmnibenchError(where, f"bad value: {exc}") from None
    if info.projection not in ("dual_fisheye", "equirect", "perspective"):
        raise OmnibenchError(f"{where}.projection", f"unknown projection {info.projection!r} "
                             "(dual_fisheye, equirect or perspective)")
    if info.num_frames < 1 or info.fps <= 0:
        raise OmnibenchError(where, "num_frames and fps must be positive")
    start, stop = info.scored_range
    if not 0 <= start < stop <= info.num_frames:
        raise OmnibenchError(f"{where}.evaluated_frames", f"[{start}, {stop}) is not inside [0, {info.num_frames})")
    return info


def _pair(v: Any, where: str) -> tuple[int, int]:
    if not isinstance(v, list | tuple) or len(v) != 2 or not all(isinstance(x, int) and not isinstance(x, bool)
                                                               for x in v):
        raise OmnibenchError(where, f"expected two integers, got {v!r}")
    return int(v[0]), int(v[1])


def _key(d: dict, key: str, path: Path, kind: type | tuple[type, ...], prefix: str = "") -> Any:
    if key not in d:
        raise OmnibenchError(f"{path}: {prefix}{key}", "required key is missing")
    v = d[key]
    if not isinstance(v, kind) or isinstance(v, bool):
        raise OmnibenchError(f"{path}: {prefix}{key}", f"wrong type {type(v).__name__}")
    return v


def _plain(v: Any) -> Any:
    if isinstance(v, Mapping):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_plain(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    return v


def _dump(doc: dict[str, Any]) -> str:
    """JSON with one object row per line (readable, diffable, and errors point at a row)."""
    objects = doc["objects"]
    head = {k: v for k, v in doc.items() if k not in ("objects", "frame_conditions")}
    text = json.dumps(head, indent=2, allow_nan=True)[:-2]
    lines = [text + ",", '  "objects": {', f'    "columns": {json.dumps(objects["columns"])},']
    if "rows" in objects:
        rows = objects["rows"]
        lines.append('    "rows": [')
        lines.extend(f"      {json.dumps(r, allow_nan=True)}{',' if i < len(rows) - 1 else ''}" for i, r in enumerate(rows))
        lines.append("    ]")
    else:
        lines.append(f'    "parquet": {json.dumps(objects["parquet"])},')
        lines.append(f'    "count": {objects["count"]}')
    conditions = doc.get("frame_conditions")
    if conditions is None:
        lines += ["  }", "}", ""]
        return "\n".join(lines)
    lines += ["  },", '  "frame_conditions": {']
    lines += [f"    {json.dumps(k)}: {json.dumps(conditions[k])}," for k in ("window_frames", "threshold", "columns")]
    rows = conditions["rows"]
    lines.append('    "rows": [')
    lines.extend(f"      {json.dumps(r)}{',' if i < len(rows) - 1 else ''}" for i, r in enumerate(rows))
    lines += ["    ]", "  }", "}", ""]
    return "\n".join(lines)
