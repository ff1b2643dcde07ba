"""Failure cases of a detector: its missed objects (FN) and its false detections (FP), chosen for the gallery.

The match tables of a run (one per clip and detector, ``matches-0.parquet``) say for every
scored ground-truth instance whether it was ``missed`` and for every detection whether it was
``fp`` (``docs/metrics.md``, matching). :func:`failure_cases` groups them by kind, class and
distance bin and keeps at most ``per_group`` cases of each group, chosen by a seeded
generator, so the gallery's size is bounded and the same run gives the same gallery:

* an FN group is one (class, distance bin) of the ground truth; its cases are distinct
  objects first (an object missed for many frames shows once, at one of its missed
  frames, before any object shows twice);
* a false detection belongs to no object and so to no class: its group is the distance
  bin of its box (:func:`omnibench.clips.camera.geometry_for`, the box's bottom centre, as
  for ground truth), class :data:`NO_OBJECT`.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pandas as pd

from omnibench.evaluation.detection_rate import assign_bins

#: Kind of a missed ground-truth object.
FN = "fn"
#: Kind of a detection on no object.
FP = "fp"
#: The class of a false detection's group.
NO_OBJECT = "no object"
#: The most cases kept per (method, class, bin, kind).
MAX_PER_GROUP = 6


@dataclass(frozen=True)
class FailureCase:
    """One missed object or false detection, where to find it and what it was.

    Parameters
    ----------
    kind : {"fn", "fp"}
        Missed object or false detection.
    clip_id : str
        The clip.
    frame : int
        0-based frame index.
    cls : str
        The object's class (:data:`NO_OBJECT` for a false detection).
    bin : str
        Distance-bin label (``"5-10"``, ``">=35"``, ``"unknown"``).
    box : tuple of float
        ``(x, y, w, h)`` in the detector's processing image.
    distance_m : float
        Ground distance of the box, NaN when unknown.
    object_key : int
        The ground-truth object (-1 for a false detection).
    """

    kind: str
    clip_id: str
    frame: int
    cls: str
    bin: str
    box: tuple[float, float, float, float]
    distance_m: float
    object_key: int = -1


@dataclass(frozen=True)
class CaseGroup:
    """The cases of one (kind, class, bin) and how many there were in all.

    Parameters
    ----------
    kind, cls, bin : str
        What the group holds.
    total : int
        Instances of this kind, class and bin in the run (frames x objects, or detections).
    objects : int
        Distinct objects among them (the number of false detections for an FP group).
    cases : tuple of FailureCase
        The chosen ones, at most ``per_group``, in frame order.
    """

    kind: str
    cls: str
    bin: str
    total: int
    objects: int
    cases: tuple[FailureCase, ...]


#: The columns of a match table that :func:`failure_cases` reads.
MATCH_COLUMNS = ["kind", "status", "frame", "cls", "distance_m", "bin", "object", "x", "y", "w", "h"]
#: ``distance(clip_id, boxes) -> metres`` of the boxes' bottom centres (NaN when unknown).
DistanceOf = Callable[[str, np.ndarray], np.ndarray]


def failure_cases(matches: Sequence[tuple[str, pd.DataFrame]], edges: Sequence[float], *, seed: int,
                  method: str, distance_of: DistanceOf | None = None,
                  per_group: int = MAX_PER_GROUP) -> list[CaseGroup]:
    """The FN and FP groups of one detector over its clips, each with at most ``per_group`` chosen cases.

    Parameters
    ----------
    matches : sequence of (str, DataFrame)
        ``(clip_id, match table)`` of every clip the detector ran on.
    edges : sequence of float
        The run's distance-bin edges (``EvaluationSettings.distance_bins_m``).
    seed : int
        Seed of the choice (the run's bootstrap seed); the method, kind, class and bin are mixed into it.
    method : str
        The detector label (part of the seed, so methods are not sampled in lock step).
    distance_of : callable, optional
        Ground distance of false detections' boxes per clip; None: their bin is ``unknown``.
    per_group : int
        The most cases kept per group.

    Returns
    -------
    list of CaseGroup
        FN groups first, then FP groups; within a kind by class, then by bin in distance order.
    """
    fn_rows: list[_Rows] = []
    fp_rows: list[_Rows] = []
    for clip_id, table in matches:
        kinds, status = table["kind"], table["status"]
        gt = ((kinds == "gt") & (status == "missed")).to_numpy(bool)
        if gt.any():
            fn_rows.append(_rows(clip_id, table, gt, table["cls"][gt].astype(str).to_numpy(object),
                                 table["distance_m"].to_numpy(float)[gt],
                                 table["bin"][gt].astype(str).to_numpy(object),
                                 table["object"][gt].to_numpy(np.int64)))
        det = ((kinds == "det") & (status == "fp")).to_numpy(bool)
        if det.any():
            boxes = np.stack([table[c].to_numpy(float)[det] for c in ("x", "y", "w", "h")], axis=1)
            n = len(boxes)
            distance = distance_of(clip_id, boxes) if distance_of is not None else np.full(n, math.nan)
            fp_rows.append(_rows(clip_id, table, det, np.full(n, NO_OBJECT, dtype=object), distance,
                                 assign_bins(distance, edges), np.full(n, -1, dtype=np.int64)))
    groups = []
    order = {label: i for i, label in enumerate(_bin_order(edges))}
    for kind, parts in ((FN, fn_rows), (FP, fp_rows)):
        if not parts:
            continue
        rank = {clip_id: k for k, clip_id in enumerate(sorted({str(part.clip_id[0]) for part in parts}))}
        rows = _Rows(*(np.concatenate(column) for column in zip(*parts, strict=True)))
        clip_code = np.concatenate([np.full(len(part.frame), rank[str(part.clip_id[0])]) for part in parts])
        at = np.lexsort((rows.y, rows.x, rows.frame, clip_code))  # by clip id, frame, x, y; ties keep their order
        rows, clip_code = rows.take(at), clip_code[at]
        owner = _pair_codes(clip_code, rows.object)
        cls_code, cls_names = pd.factorize(rows.cls)
        bin_code, bin_names = pd.factorize(rows.bin)
        group_of = cls_code.astype(np.int64) * len(bin_names) + bin_code
        by_group = np.argsort(group_of, kind="stable")
        present = np.unique(group_of)
        bounds = np.searchsorted(group_of[by_group], np.append(present, present[-1] + 1))
        positions = {(str(cls_names[g // len(bin_names)]), str(bin_names[g % len(bin_names)])):
                     by_group[bounds[j]:bounds[j + 1]] for j, g in enumerate(present)}
        keys = sorted(positions, key=lambda k: (k[0], order.get(k[1], len(order))))
        for cls, label in keys:
            where = positions[(cls, label)]
            rng = np.random.default_rng([seed, zlib.crc32(f"{method}|{kind}|{cls}|{label}".encode())])
            picks = _choose(owner[where], kind, per_group, rng)
            cases = tuple(_case(kind, rows, k) for k in where[np.sort(picks)])
            objects = len(np.unique(owner[where])) if kind == FN else len(where)
            groups.append(CaseGroup(kind, str(cls), str(label), len(where), int(objects), cases))
    return groups


def _pair_codes(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """An integer per row, equal for two rows exactly when both their ``first`` and ``second`` are."""
    first, second = first.astype(np.int64), second.astype(np.int64)
    if not len(first):
        return first
    low, span = int(second.min()), int(second.max()) - int(second.min()) + 1
    if span * (int(first.max()) + 1) < 2**62:
        return np.asarray(first * span + (second - low), dtype=np.int64)
    codes = np.unique(np.stack([first, second], axis=1), axis=0, return_inverse=True)[1]
    return np.asarray(codes, dtype=np.int64).reshape(-1)


class _Rows(NamedTuple):
    """The columns a case needs, as numpy arrays of one length (fast to sort, group and read)."""

    clip_id: np.ndarray
    frame: np.ndarray
    cls: np.ndarray
    bin: np.ndarray
    x: np.ndarray
    y: np.ndarray
    w: np.ndarray
    h: np.ndarray
    distance_m: np.ndarray
    object: np.ndarray

    def take(self, at: np.ndarray) -> _Rows:
        """The rows at positions ``at``, in that order."""
        return _Rows(*(column[at] for column in self))


def _rows(clip_id: str, table: pd.DataFrame, keep: np.ndarray, cls: np.ndarray, distance: np.ndarray,
          bins: np.ndarray, objects: np.ndarray) -> _Rows:
    """The rows ``keep`` of a match table, with their class, distance, bin and object as given."""
    x, y, w, h = (table[c].to_numpy(float)[keep] for c in ("x", "y", "w", "h"))
    return _Rows(np.full(len(x), clip_id, dtype=object), table["frame"].to_numpy(np.int64)[keep], cls,
                 np.asarray(bins, dtype=object), x, y, w, h, np.asarray(distance, dtype=float), objects)


def _choose(owners: np.ndarray, kind: str, per_group: int, rng: np.random.Generator) -> np.ndarray:
    """Positions of ``per_group`` rows of a group (in frame order): at random, and for FN one frame of each of up
    to ``per_group`` distinct objects (``owners``) before a second frame of any."""
    shuffled = rng.permutation(len(owners))
    if kind == FP or len(owners) <= per_group:
        return shuffled[:per_group]
    first = np.zeros(len(shuffled), dtype=bool)
    first[np.unique(owners[shuffled], return_index=True)[1]] = True  # each owner's first place in the shuffle
    return np.concatenate([shuffled[first], shuffled[~first]])[:per_group]


def _case(kind: str, rows: _Rows, k: int) -> FailureCase:
    return FailureCase(kind=kind, clip_id=str(rows.clip_id[k]), frame=int(rows.frame[k]), cls=str(rows.cls[k]),
                       bin=str(rows.bin[k]), box=(float(rows.x[k]), float(rows.y[k]), float(rows.w[k]),
                                                  float(rows.h[k])),
                       distance_m=float(rows.distance_m[k]), object_key=int(rows.object[k]))


def _bin_order(edges: Sequence[float]) -> list[str]:
    from omnibench.evaluation.detection_rate import bin_labels

    return list(bin_labels(edges))
