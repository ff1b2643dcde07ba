"""MOTChallenge text files: ground truth (``gt/gt.txt`` + ``seqinfo.ini``) and tracker results.

Layouts (``docs/formats.md``, MOTChallenge; 1-based frames and ids,
comma-separated):

* ground truth ``frame, id, bb_left, bb_top, bb_width, bb_height, flag, class, visibility``
  (``flag`` 0 = ignore); 6- and 7-column rows (no class) and 10-column MOT15 rows
  ``..., conf, x, y, z`` are read too, their class being label ``-1``;
* tracker results ``frame, id, bb_left, bb_top, bb_width, bb_height, conf, -1, -1, -1``
  (what TrackEval's ``MotChallenge2DBox`` reads from ``<tracker>/data/<seq>.txt``);
* ``seqinfo.ini`` ``[Sequence]`` with ``name, imDir, frameRate, seqLength, imWidth,
  imHeight, imExt``. The writer adds an ``[omnibench]`` section (frames path, projection,
  camera, evaluated range, exhaustive flag, class codes) that MOTChallenge tools ignore and
  that lets a converted clip read back to the same clip.

An id of ``-1`` means "no identity" (``track_id`` None). Boxes are written to 1e-3 px;
ERP boxes keep ``x + w > W`` (periodic convention), never cut.

Ignore rules (TrackEval's ``MotChallenge2DBox`` pre-processing, MOT16/17/20): rows of the
distractor classes (2 person on vehicle, 7 static person, 8 distractor, 12 reflection; also 6
non-motorized vehicle when the sequence name starts with ``MOT20``) are ignored objects whose
matched prediction is removed (``ignore_rule="match"``), whatever their flag; every other row with
flag 0, and the occluders 9-11, are ignored objects that remove nothing (``ignore_rule="none"``:
a prediction on them stays a false positive). These rules apply to the MOT17 class codes (no
class map given); rows that are ignored may have id ``-1`` beside rows with ids. The writer
keeps what MOTChallenge cannot say in its own class codes, declared in ``[omnibench] classes``
as ``CODE:CLASS:RULE`` (``103:vehicle:match``, ``208:other:region``).
"""

from __future__ import annotations

import configparser
import io
import json
import math
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from omnibench import storage
from omnibench.camera.seam import Box, wrap_x_array
from omnibench.clips.classes import MOT17_LABELS, ClassMap
from omnibench.clips.formats.mot_text import parse_rows
from omnibench.clips.formats.object_table import FrameTable, frame_table, has_duplicate_ids
from omnibench.clips.formats.options import (
    ReadOptions,
    assemble_clip,
    dropped_rows_warning,
    frame_of,
    frameless_size,
    relative_path,
)
from omnibench.clips.groundtruth import DuplicateIds, GroundTruthBuilder, outside_image
from omnibench.clips.limits import (
    MAX_BOX_PX,
    MAX_FRAME_INDEX,
    MAX_IMAGE_SIDE,
    box_too_large,
    check_clip_id,
    check_fps,
    check_track_id,
    parse_integer,
)
from omnibench.clips.model import IGNORE_RULES, Clip, ClipInfo, ClipInput, GroundTruthObject
from omnibench.clips.sources import (
    IMAGE_SUFFIXES,
    VIDEO_SUFFIXES,
    AnnotationOnlySource,
    FrameSource,
    ImageFolderSource,
    ImageListSource,
    VideoSource,
    open_source,
)
from omnibench.errors import OmnibenchError

MOT_DEFAULT_LABELS: dict[str, str | None] = {**MOT17_LABELS, "9": "other", "10": "other", "11": "other",
                                              "12": "other", "-1": "pedestrian"}
"""MOT17 class codes plus ``-1`` (rows without a class: MOT15 is pedestrians only); occluders and
reflections are kept as ignored objects (module docstring), as TrackEval matches against them."""

WRITE_CODES: dict[str, int] = {"pedestrian": 1, "cyclist": 2, "vehicle": 3, "other": 8, "wheelchair": 14}
"""Class codes the writer uses (MOT17 codes where one exists; 14 = wheelchair, declared in seqinfo.ini)."""

DISTRACTOR_CODES: frozenset[str] = frozenset({"2", "7", "8", "12"})
"""MOT16/17 classes whose matched predictions TrackEval removes (person on vehicle, static person,
distractor, reflection); MOT20 adds 6 (non-motorized vehicle)."""

OCCLUDER_CODES: frozenset[str] = frozenset({"9", "10", "11"})
"""MOT16/17 occluders: never scored, removing nothing (TrackEval drops them after its matching)."""

RULE_OFFSETS: dict[str, int] = {"match": 100, "region": 200}
"""Writer: class code offset of ignored objects with these rules (``none`` keeps the plain code and flag 0)."""

RESULT_COLUMNS: tuple[str, ...] = ("frame", "track_id", "x", "y", "w", "h", "conf")


def read_mot(path: str | Path, options: ReadOptions | None = None) -> Clip:
    """Read a MOTChallenge sequence folder, or a bare ground-truth text file.

    Parameters
    ----------
    path : str or Path
        A sequence folder (``gt/gt.txt``, ``seqinfo.ini``, ``img1/`` or the frames named
        in ``seqinfo.ini``) or a ground-truth ``.txt`` file (frames from ``options.frames``,
        a ``seqinfo.ini`` beside it, or the only video beside it).
    options : ReadOptions, optional
        Facts the files do not carry (projection, camera, class map, exhaustive ...).

    Raises
    ------
    OmnibenchError
        For missing files, a malformed line (``gt.txt:LINE``), a frame beyond the
        sequence, an unknown class code, a bad box, a duplicate id in one frame, or a
        frame count mismatch between the frames and ``seqLength``.
    """
    options = options or ReadOptions()
    path = Path(path)
    if path.is_dir():
        folder, gt_file = path, path / "gt" / "gt.txt"
    else:
        gt_file = path
        folder = path.parent.parent if path.parent.name == "gt" else path.parent
    if not gt_file.is_file():
        raise OmnibenchError(str(gt_file), "MOTChallenge ground-truth file not found")
    seqinfo = _read_seqinfo(folder / "seqinfo.ini")
    extra = seqinfo.get("omnibench", {})
    seq = seqinfo.get("Sequence", {})
    source = _frames(folder, gt_file, seq, extra, options)
    ini_path = folder / "seqinfo.ini"
    rate = _float_key(seq, "framerate", ini_path)
    if rate is not None:
        check_fps(rate, f"{ini_path}: frameRate")
    fps = options.fps or rate or source.fps
    if not fps:
        raise OmnibenchError(str(gt_file), "frame rate unknown: give fps (manifest or seqinfo.ini frameRate)")
    length = _count_key(seq, "seqlength", ini_path, MAX_FRAME_INDEX + 1)
    num_frames = length if length is not None else len(source)
    _check_image_size(seq, ini_path, source.size)
    projection = options.projection or extra.get("projection") or "perspective"
    codes = extra.get("classes")
    if seq.get("name"):
        check_clip_id(seq["name"], f"{ini_path}: name")
    name = options.clip_id or seq.get("name") or folder.name
    if codes:
        labels, rules = _parse_codes(codes, folder / "seqinfo.ini")
    elif options.class_map is None:
        labels, rules = MOT_DEFAULT_LABELS, mot_rules(seq.get("name") or folder.name)
    else:
        labels, rules = {}, {}
    class_map = options.class_map or ClassMap(labels, "MOTChallenge class codes")
    size = source.size
    periodic_width = size[0] if projection in ("dual_fisheye", "equirect") else None
    ground_truth, has_ids, warnings = read_mot_ground_truth(gt_file, class_map, num_frames, periodic_width, size,
                                                            rules, duplicate_ids=options.duplicate_ids, source=source,
                                                            kept=options.kept)
    evaluated = tuple(int(v) for v in extra["evaluatedframes"].split()) if extra.get("evaluatedframes") else None
    last = max((f for f, objs in ground_truth.items() if objs), default=-1)
    if evaluated is None and length is None and ground_truth and last < num_frames - 1:
        evaluated = (0, last + 1)  # a gt.txt alone does not say how long it is: frames after its last row are unannotated
    info = ClipInfo(
        clip_id=name,
        fps=float(fps), frame_size=size, num_frames=num_frames, projection=projection,
        camera=dict(options.camera) or json.loads(extra.get("camera", "{}")),
        evaluated_frames=evaluated,
        exhaustive=options.exhaustive if options.exhaustive is not None else extra.get("exhaustive", "true") == "true",
        has_track_ids=has_ids, source=str(path),
    )
    seqinfo_file = folder / "seqinfo.ini"
    inputs = [ClipInput("annotation", seqinfo_file)] if seqinfo_file.is_file() else []
    return assemble_clip(info, source, gt_file, ground_truth, warnings=warnings, inputs=inputs)


def frameless_sequence_size(path: str | Path) -> tuple[int, int] | None:
    """``(imWidth, imHeight)`` of a MOTChallenge sequence that comes without its frames, else None.

    A sequence folder (or its ``gt/gt.txt``) whose ``seqinfo.ini`` names the image size while the
    frames are not there (no ``imDir`` folder, no ``[omnibench] frames``, no video beside it) can be
    scored from its annotation alone (``omnibench evaluate``; ``read_mot`` with
    ``ReadOptions(without_frames=size)``, which takes the sequence length from ``seqLength``).
    """
    path = Path(path)
    folder = path if path.is_dir() else (path.parent.parent if path.parent.name == "gt" else path.parent)
    ini_path = folder / "seqinfo.ini"
    if not ((folder / "gt" / "gt.txt").is_file() if path.is_dir() else path.suffix.lower() == ".txt"):
        return None
    seqinfo = _read_seqinfo(ini_path)
    seq, extra = seqinfo.get("Sequence", {}), seqinfo.get("omnibench", {})
    if extra.get("frames") or (seq.get("imdir") and (folder / seq["imdir"]).is_dir()):
        return None
    if any(p.suffix.lower() in VIDEO_SUFFIXES for p in folder.iterdir()):
        return None
    width = _count_key(seq, "imwidth", ini_path, MAX_IMAGE_SIDE)
    height = _count_key(seq, "imheight", ini_path, MAX_IMAGE_SIDE)
    return None if width is None or height is None else (width, height)


def mot_rules(sequence: str) -> dict[str, str]:
    """Ignore rules of the MOT17 class codes (module docstring) for a sequence of this name."""
    distractors = DISTRACTOR_CODES | ({"6"} if sequence.upper().startswith("MOT20") else set())
    return {**{c: "none" for c in OCCLUDER_CODES}, **{c: "match" for c in distractors}}


def read_mot_ground_truth(path: Path, class_map: ClassMap, num_frames: int | None, periodic_width: float | None,
                          image_size: tuple[int, int] | None = None, rules: Mapping[str, str] | None = None, *,
                          duplicate_ids: DuplicateIds = "error", source: FrameSource | None = None,
                          kept: Callable[[int], bool] | None = None
                          ) -> tuple[dict[int, tuple[GroundTruthObject, ...]], bool, tuple[str, ...]]:
    """Parse a ground-truth text file into objects per 0-based frame.

    A box entirely outside ``image_size`` (when given) is an error naming its line.

    Parameters
    ----------
    rules : mapping of str to str, optional
        Class code -> ignore rule of the rows of that code (ignored whatever their flag);
        rows of other codes are ignored with rule ``none`` when their flag is 0.
    duplicate_ids : {"error", "drop"}
        An id twice in one frame: refused, or its rows of that frame taken out of scoring
        (:class:`~omnibench.clips.groundtruth.GroundTruthBuilder`).
    source : FrameSource, optional
        The frames: in a sampled image set a row's frame number is an image's file number
        (:func:`~omnibench.clips.formats.options.frame_of`); rows of a number no image has are counted in a warning.
    kept : callable, optional
        Whether a row of a 0-based frame is read (:meth:`ReadOptions.kept`, the frame range); others are skipped.

    Returns
    -------
    ground_truth : dict
        Objects per frame.
    has_track_ids : bool
        False when every scored (not ignored) row has id ``-1``.
    warnings : tuple of str
        The rows dropped for duplicated ids, when any (one line).
    """
    rules = rules or {}
    sampled = getattr(source, "numbers", None) is not None  # frame numbers from the image names
    if kept is None and not sampled:  # the bulk reader maps row numbers to frames one to one
        fast = _bulk_ground_truth(path, class_map, num_frames, periodic_width, image_size, rules)
        if fast is not None:
            return fast
    builder = GroundTruthBuilder(num_frames, periodic_width, image_size, duplicate_ids=duplicate_ids)
    any_id = anonymous = False
    dropped, first_dropped = 0, None
    for lineno, fields in _lines(path):
        where = f"{path}:{lineno}"
        number, track_id, box = _frame_id_box(fields, where)
        frame = frame_of(source, number + 1) if source is not None else number
        if frame is None:
            dropped, first_dropped = dropped + 1, first_dropped or number + 1
            continue
        if kept is not None and not kept(frame):
            continue
        n = len(fields)
        flag = _number(fields[6], where, "flag") if n in (7, 9) or n > 10 else 1.0
        label = _label(fields[7]) if n == 9 or n > 10 else "-1"
        visibility = _number(fields[8], where, "visibility") if n == 9 or n > 10 else 1.0
        cls = class_map.canonical(label, where)
        if cls is None:
            continue
        rule = rules.get(label, "none" if flag == 0 else None)
        if rule is None:
            any_id = any_id or track_id is not None
            anonymous = anonymous or track_id is None
        builder.add(frame, GroundTruthObject(track_id, cls, box, visibility=min(max(visibility, 0.0), 1.0),
                                             ignore=rule is not None, ignore_rule=rule or "region"),
                    f"{where} (frame {frame + 1})")
    if any_id and anonymous:
        raise OmnibenchError(str(path), "some scored rows have id -1 (no identity) and others an id: use one or the "
                             "other (ignored rows, flag 0, may have id -1)")
    warnings = (*builder.warnings(str(path)), *dropped_rows_warning(str(path), dropped, first_dropped))
    return builder.build(), any_id or not anonymous, warnings


def _ground_truth_fields(n: int) -> tuple[int, ...]:
    """The fields after the box that the ground-truth reader reads from rows of ``n`` fields (flag, class,
    visibility)."""
    if n == 9 or n > 10:
        return (6, 7, 8)
    return (6,) if n == 7 else ()


def _bulk_ground_truth(path: Path, class_map: ClassMap, num_frames: int | None, periodic_width: float | None,
                       image_size: tuple[int, int] | None, rules: Mapping[str, str]
                       ) -> tuple[FrameTable | dict[int, tuple[GroundTruthObject, ...]], bool, tuple[str, ...]] | None:
    """:func:`read_mot_ground_truth` on columns (:mod:`omnibench.clips.formats.mot_text`), or None when a row
    breaks a rule (or needs what only the line reader does): the line reader then names it.

    The result is what the line reader gives for a valid file: the same objects in the same order per frame
    (held as a :class:`~omnibench.clips.formats.object_table.FrameTable`), without warnings (a duplicated id
    is left to the line reader, which refuses or drops it).
    """
    rows = parse_rows(path, extra=_ground_truth_fields)
    if rows is None:
        return None
    n = rows.fields
    count = len(rows)
    flag = rows.extra[6] if n in (7, 9) or n > 10 else np.ones(count)
    if n == 9 or n > 10:
        code, visibility = rows.extra[7], rows.extra[8]
        if not np.all(code == np.round(code)) or np.abs(code).max(initial=0) >= 2**53:
            return None  # a class code that is no integer keeps its text as its label: the line reader's case
    else:
        code, visibility = np.full(count, -1.0), np.ones(count)
    values, inverse = np.unique(code, return_inverse=True)
    labels = [str(int(v)) for v in values.tolist()]
    try:
        classes = [class_map.canonical(label, str(path)) for label in labels]
    except OmnibenchError:
        return None
    frame = rows.frame - 1
    keep = np.array([c is not None for c in classes], dtype=bool)[inverse]
    if num_frames is not None and frame.size and frame.max() >= num_frames:
        return None
    box = rows.box
    if image_size is not None and np.any(keep & outside_image(box[:, 0], box[:, 1], box[:, 2], box[:, 3], image_size,
                                                             periodic_width is not None)):
        return None
    ids = rows.track_id
    label_rule = np.array([rules.get(label, "") for label in labels], dtype=object)[inverse]
    rule = np.where(label_rule != "", label_rule, np.where(flag == 0, "none", ""))
    scored = keep & (rule == "")
    has_id = ids != -1
    any_id, anonymous = bool(np.any(scored & has_id)), bool(np.any(scored & ~has_id))
    if any_id and anonymous:
        return None
    frame, ids, has_id, box, rule = frame[keep], ids[keep], has_id[keep], box[keep], rule[keep]
    if not frame.size:
        return {}, any_id or not anonymous, ()
    if has_duplicate_ids(frame[has_id], ids[has_id]):
        return None
    x = box[:, 0].copy()
    if periodic_width is not None:
        out = (x < 0) | (x >= periodic_width)
        x[out] = wrap_x_array(x[out], periodic_width)
    cls = np.array(classes, dtype=object)[inverse][keep]
    table = frame_table(frame, np.where(has_id, ids, 0), has_id, np.stack([x, box[:, 1], box[:, 2], box[:, 3]]),
                        cls, visibility=np.minimum(np.maximum(visibility[keep], 0.0), 1.0), ignore=rule != "",
                        ignore_rule=np.where(rule == "", "region", rule))
    return table, any_id or not anonymous, ()


def write_mot(folder: str | Path, info: ClipInfo, ground_truth: Mapping[int, Iterable[GroundTruthObject]], *,
              frames: str | Path | None = None, exact: bool = False) -> Path:
    """Write a MOTChallenge sequence folder: ``gt/gt.txt`` and ``seqinfo.ini``.

    Parameters
    ----------
    folder : str or Path
        The sequence folder (created).
    info : ClipInfo
        The clip.
    ground_truth : mapping
        Objects per 0-based frame.
    frames : str or Path, optional
        The clip's video or image folder, recorded relative to ``folder`` in the
        ``[omnibench]`` section; an image folder is also MOTChallenge's ``imDir`` (with its
        ``imExt``), a video leaves both out (MOTChallenge has no video).
    exact : bool
        Write box values as the shortest text that reads back as the same double (default: 1e-3 px).

    Returns
    -------
    Path
        The ``gt/gt.txt`` path.

    Raises
    ------
    OmnibenchError
        When the clip has rotated boxes (MOTChallenge files have no angle).
    """
    folder = Path(folder)
    if any(o.angle_deg for objs in ground_truth.values() for o in objs):
        raise OmnibenchError(str(folder), "the clip has rotated boxes, which MOTChallenge files cannot hold "
                             "(convert to native, coco or cvat instead)")
    lines = []
    used: set[int] = set()
    for frame in sorted(ground_truth):
        objs = sorted(ground_truth[frame], key=lambda o: (-1 if o.track_id is None else o.track_id))
        for o in objs:
            b = o.box
            code = WRITE_CODES[o.cls] + (RULE_OFFSETS.get(o.ignore_rule, 0) if o.ignore else 0)
            used.add(code)
            num = _exact if exact else _fmt
            lines.append(f"{frame + 1},{-1 if o.track_id is None else o.track_id},{num(b.x)},{num(b.y)},"
                         f"{num(b.w)},{num(b.h)},{0 if o.ignore else 1},{code},{_fmt(o.visibility)}")
    gt_path = storage.write_text(folder / "gt" / "gt.txt", "\n".join(lines) + ("\n" if lines else ""))
    ini = configparser.ConfigParser()
    ini.optionxform = str  # keep MOTChallenge's camelCase keys
    sequence = {"name": info.clip_id, "frameRate": _fmt(info.fps), "seqLength": str(info.num_frames),
                "imWidth": str(info.frame_size[0]), "imHeight": str(info.frame_size[1])}
    image_dir = Path(frames) if frames is not None and Path(frames).is_dir() else None
    if image_dir is not None:
        suffixes = sorted({f.suffix.lower() for f in image_dir.iterdir() if f.suffix.lower() in IMAGE_SUFFIXES})
        sequence["imDir"] = relative_path(image_dir.resolve(), folder.resolve())
        if len(suffixes) == 1:
            sequence["imExt"] = suffixes[0]
    ini["Sequence"] = sequence
    extra = {"projection": info.projection, "exhaustive": "true" if info.exhaustive else "false",
             "camera": json.dumps(dict(info.camera), sort_keys=True),
             "classes": ",".join([f"{code}:{cls}" for cls, code in WRITE_CODES.items()]
                                 + [f"{code + off}:{cls}:{rule}" for rule, off in RULE_OFFSETS.items()
                                    for cls, code in WRITE_CODES.items() if code + off in used])}
    if frames is not None:
        extra["frames"] = relative_path(frames, folder)
    if info.evaluated_frames:
        extra["evaluatedFrames"] = f"{info.evaluated_frames[0]} {info.evaluated_frames[1]}"
    ini["omnibench"] = extra
    text = _ini_text(ini)
    storage.write_text(folder / "seqinfo.ini", text)
    return gt_path


def write_mot_results(path: str | Path, table: pd.DataFrame, *, exact: bool = False) -> Path:
    """Write a tracker result file for TrackEval / motmetrics.

    Parameters
    ----------
    path : str or Path
        ``<trackers>/<name>/data/<seq>.txt``.
    table : DataFrame
        Columns ``frame`` (0-based), ``track_id``, ``x``, ``y``, ``w``, ``h`` and optionally
        ``conf`` (default 1); rows without a box (NaN) are left out, as the format has no
        way to say "track alive without a box".
    exact : bool
        Write box values as the shortest text that reads back as the same double (default: 1e-3 px).

    Returns
    -------
    Path
        ``path``.
    """
    missing = [c for c in ("frame", "track_id", "x", "y", "w", "h") if c not in table.columns]
    if missing:
        raise OmnibenchError(str(path), f"track table lacks columns {missing}")
    df = table.dropna(subset=["x", "y", "w", "h"]).sort_values(["frame", "track_id"], kind="stable")
    conf = df["conf"] if "conf" in df.columns else pd.Series(1.0, index=df.index)
    num = _exact if exact else _fmt
    lines = [f"{int(f) + 1},{int(t)},{num(x)},{num(y)},{num(w)},{num(h)},{_fmt(c)},-1,-1,-1"
             for f, t, x, y, w, h, c in zip(df["frame"], df["track_id"], df["x"], df["y"], df["w"], df["h"], conf,
                                            strict=True)]
    return storage.write_text(path, "\n".join(lines) + ("\n" if lines else ""))


def read_mot_results(path: str | Path) -> pd.DataFrame:
    """Read a tracker result (or detection) file into a table with 0-based frames.

    Returns
    -------
    DataFrame
        Columns :data:`RESULT_COLUMNS`; ``conf`` is 1.0 for 6-column rows.

    Raises
    ------
    OmnibenchError
        ``<file>:LINE`` for a malformed line or a bad box.
    """
    path = Path(path)
    if not path.is_file():
        raise OmnibenchError(str(path), "tracker result file not found")
    bulk = parse_rows(path, extra=lambda n: (6,) if n > 6 else ())
    if bulk is not None:
        conf = bulk.extra.get(6, np.ones(len(bulk)))
        return pd.DataFrame({"frame": (bulk.frame - 1).astype(np.int32), "track_id": bulk.track_id,
                             "x": bulk.box[:, 0], "y": bulk.box[:, 1], "w": bulk.box[:, 2], "h": bulk.box[:, 3],
                             "conf": conf})
    rows = []
    for lineno, fields in _lines(path):
        where = f"{path}:{lineno}"
        frame, track_id, box = _frame_id_box(fields, where)
        conf = _number(fields[6], where, "conf") if len(fields) > 6 else 1.0
        rows.append((frame, -1 if track_id is None else track_id, box.x, box.y, box.w, box.h, conf))
    df = pd.DataFrame.from_records(rows, columns=list(RESULT_COLUMNS))
    return df.astype({"frame": "int32", "track_id": "int64", "x": "float64", "y": "float64", "w": "float64",
                      "h": "float64", "conf": "float64"})


def _lines(path: Path) -> Iterable[tuple[int, list[str]]]:
    """Non-empty lines of a comma-separated file, with 1-based line numbers and stripped fields."""
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise OmnibenchError(str(path), "not a text file") from None
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        fields = [f.strip() for f in line.split(",")]
        if len(fields) < 6:
            raise OmnibenchError(f"{path}:{lineno}", f"malformed line: {len(fields)} fields, need at least 6 "
                                 "(frame, id, bb_left, bb_top, bb_width, bb_height, ...)")
        yield lineno, fields


def _frame_id_box(fields: list[str], where: str) -> tuple[int, int | None, Box]:
    """Frame (0-based), id (None for -1) and box of a row; ids exact, every number within its bound
    (:mod:`omnibench.clips.limits`)."""
    frame = parse_integer(fields[0], where, "frame")
    if frame < 1:
        raise OmnibenchError(where, f"frame {frame} < 1 (MOTChallenge frames are 1-based)")
    if frame - 1 > MAX_FRAME_INDEX:
        raise OmnibenchError(where, f"frame {frame} is past the largest frame number {MAX_FRAME_INDEX + 1}")
    track = parse_integer(fields[1], where, "id")
    if track != -1:
        check_track_id(track, where)
    box = Box(*(_number(v, where, name) for v, name in zip(fields[2:6], ("bb_left", "bb_top", "bb_width",
                                                                            "bb_height"), strict=True)))
    if not all(math.isfinite(v) for v in box.as_tuple()) or box.w < 0 or box.h < 0:
        raise OmnibenchError(where, f"box {box.as_tuple()} has a NaN, infinite or negative value")
    if box_too_large(box.as_tuple()):
        raise OmnibenchError(where, f"box {box.as_tuple()} has a coordinate or size past {MAX_BOX_PX:g} px")
    return frame - 1, (None if track == -1 else track), box


def _number(text: str, where: str, name: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise OmnibenchError(where, f"malformed line: {name} {text!r} is not a number") from None


def _label(text: str) -> str:
    """Class code as a label string (``1.0`` -> ``1``)."""
    try:
        v = float(text)
    except ValueError:
        return text
    return str(int(v)) if v.is_integer() else text


def _read_seqinfo(path: Path) -> dict[str, dict[str, str]]:
    if not path.is_file():
        return {}
    ini = configparser.ConfigParser()
    try:
        ini.read_string(path.read_text(encoding="utf-8"), source=str(path))
    except configparser.Error as exc:
        line = getattr(exc, "lineno", None)
        raise OmnibenchError(f"{path}:{line}" if line else str(path), f"malformed seqinfo.ini: "
                             f"{exc.message.splitlines()[0]}") from None
    return {s: {k.lower(): v for k, v in ini[s].items()} for s in ini.sections()}


def _float_key(section: dict[str, str], key: str, path: Path) -> float | None:
    if key not in section:
        return None
    try:
        return float(section[key])
    except ValueError:
        raise OmnibenchError(f"{path}: {_KEY_NAMES.get(key, key)}", f"not a number: {section[key]!r}") from None


def _count_key(section: dict[str, str], key: str, path: Path, most: int) -> int | None:
    """A positive integer key of ``seqinfo.ini`` (at most ``most``), None when absent."""
    value = _float_key(section, key, path)
    if value is None:
        return None
    if not (value.is_integer() and 1 <= value <= most):
        raise OmnibenchError(f"{path}: {_KEY_NAMES.get(key, key)}", f"must be a whole number in 1..{most}, "
                             f"got {section[key]!r}")
    return int(value)


def _check_image_size(section: dict[str, str], path: Path, size: tuple[int, int]) -> None:
    """``imWidth`` and ``imHeight``, when given, are those of the frames."""
    for key, actual in (("imwidth", size[0]), ("imheight", size[1])):
        value = _count_key(section, key, path, MAX_IMAGE_SIDE)
        if value is not None and value != actual:
            raise OmnibenchError(f"{path}: {_KEY_NAMES[key]}", f"{value} contradicts the frames, which are "
                                 f"{size[0]}x{size[1]}")


#: MOTChallenge's spelling of the ``seqinfo.ini`` keys (they are read case-insensitively).
_KEY_NAMES = {"framerate": "frameRate", "seqlength": "seqLength", "imwidth": "imWidth", "imheight": "imHeight"}


def _parse_codes(text: str, path: Path) -> tuple[dict[str, str], dict[str, str]]:
    """``CODE:CLASS[:RULE]`` items -> (code -> class, code -> ignore rule)."""
    labels, rules = {}, {}
    for part in text.split(","):
        items = [v.strip() for v in part.split(":")]
        if len(items) not in (2, 3) or (len(items) == 3 and items[2] not in IGNORE_RULES):
            raise OmnibenchError(f"{path}: classes", f"expected CODE:CLASS or CODE:CLASS:RULE items (RULE one of "
                                 f"{', '.join(IGNORE_RULES)}), got {part!r}")
        labels[items[0]] = items[1]
        if len(items) == 3:
            rules[items[0]] = items[2]
    return labels, rules


def _frames(folder: Path, gt_file: Path, seq: dict[str, str], extra: dict[str, str], options: ReadOptions
            ) -> VideoSource | ImageListSource:
    if options.without_frames is not None:
        length = _count_key(seq, "seqlength", folder / "seqinfo.ini", MAX_FRAME_INDEX + 1)
        last = length if length is not None else max((_frame_id_box(f, f"{gt_file}:{n}")[0] + 1
                                                      for n, f in _lines(gt_file)), default=0)
        if last < 1:
            raise OmnibenchError(str(gt_file), "no rows and no seqinfo.ini seqLength: the frame count is unknown")
        return AnnotationOnlySource.numbered(last, frameless_size(options, None, str(gt_file)), options.fps,
                                             str(gt_file))
    if options.frames is not None:
        return open_source(options.frames, options.frame_pattern, options.fps, options.numbering)
    seqinfo = folder / "seqinfo.ini"
    if extra.get("frames"):
        frames = options.paths.check(folder / extra["frames"], f"{seqinfo}: omnibench.frames", base=folder)
        return open_source(frames, options.frame_pattern, options.fps, options.numbering)
    if seq.get("imdir") and (folder / seq["imdir"]).is_dir():
        pattern = options.frame_pattern or (f"*{seq['imext']}" if seq.get("imext") else None)
        images = options.paths.check(folder / seq["imdir"], f"{seqinfo}: Sequence.imDir", base=folder)
        return ImageFolderSource(images, pattern, options.fps, options.numbering)
    videos = sorted(p for p in folder.iterdir() if p.suffix.lower() in VIDEO_SUFFIXES)
    if len(videos) == 1:
        return VideoSource(videos[0])
    raise OmnibenchError(str(gt_file), "cannot find the frames: no seqinfo.ini imDir folder and not exactly one "
                         "video beside it (give frames in a manifest)")


def _fmt(v: float) -> str:
    """A number with at most 3 decimals and no trailing zeros (``12``, ``12.5``, ``12.125``)."""
    v = float(v)
    if not math.isfinite(v):
        return str(v)
    text = f"{v:.3f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _exact(v: float) -> str:
    """The shortest text that reads back as the same double (``repr``)."""
    return repr(float(v))


def _ini_text(ini: configparser.ConfigParser) -> str:
    buf = io.StringIO()
    ini.write(buf, space_around_delimiters=False)
    return buf.getvalue()
