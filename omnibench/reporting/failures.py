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
from typing import Any, cast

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
    fn_rows, fp_rows = [], []
    for clip_id, table in matches:
        gt = table[(table["kind"] == "gt") & (table["status"] == "missed")]
        if len(gt):
            fn_rows.append(_plain(clip_id, gt, gt["cls"].astype(str).to_numpy(object),
                                  gt["distance_m"].to_numpy(float), gt["bin"].astype(str).to_numpy(object),
                                  gt["object"].to_numpy(np.int64)))
        det = table[(table["kind"] == "det") & (table["status"] == "fp")]
        if len(det):
            boxes = det[["x", "y", "w", "h"]].to_numpy(float)
            distance = (distance_of(clip_id, boxes) if distance_of is not None
                        else np.full(len(det), math.nan))
            fp_rows.append(_plain(clip_id, det, np.full(len(det), NO_OBJECT, dtype=object), distance,
                                  assign_bins(distance, edges), np.full(len(det), -1, dtype=np.int64)))
    groups = []
    order = {label: i for i, label in enumerate(_bin_order(edges))}
    for kind, parts in ((FN, fn_rows), (FP, fp_rows)):
        if not parts:
            continue
        rows = pd.concat(parts, ignore_index=True).sort_values(["clip_id", "frame", "x", "y"], kind="stable")
        rows = rows.reset_index(drop=True)
        positions: dict[tuple[str, str], np.ndarray] = {}
        for key, at in rows.groupby(["cls", "bin"], sort=False).indices.items():
            cls_of, bin_of = cast(tuple[object, object], key)
            positions[(str(cls_of), str(bin_of))] = np.asarray(at)
        keys = sorted(positions, key=lambda k: (k[0], order.get(k[1], len(order))))
        owner = (rows["clip_id"] + "\0" + rows["object"].astype(str)).to_numpy(object)
        for cls, label in keys:
            where = positions[(cls, label)]
            rng = np.random.default_rng([seed, zlib.crc32(f"{method}|{kind}|{cls}|{label}".encode())])
            picks = _choose(owner[where], kind, per_group, rng)
            chosen = rows.iloc[where[np.sort(picks)]]
            cases = tuple(_case(kind, r) for r in chosen.itertuples(index=False))
            objects = len(set(owner[where])) if kind == FN else len(where)
            groups.append(CaseGroup(kind, str(cls), str(label), len(where), int(objects), cases))
    return groups


def _plain(clip_id: str, rows: pd.DataFrame, cls: np.ndarray, distance: np.ndarray, bins: np.ndarray,
           objects: np.ndarray) -> pd.DataFrame:
    """The columns a case needs, in plain numpy types (fast to sort, group and read)."""
    return pd.DataFrame({"clip_id": np.full(len(rows), clip_id, dtype=object),
                         "frame": rows["frame"].to_numpy(np.int64), "cls": cls, "bin": np.asarray(bins, dtype=object),
                         "x": rows["x"].to_numpy(float), "y": rows["y"].to_numpy(float),
                         "w": rows["w"].to_numpy(float), "h": rows["h"].to_numpy(float),
                         "distance_m": np.asarray(distance, dtype=float), "object": objects})


def _choose(owners: np.ndarray, kind: str, per_group: int, rng: np.random.Generator) -> np.ndarray:
    """Positions of ``per_group`` rows of a group (in frame order): at random, and for FN one frame of each of up
    to ``per_group`` distinct objects (``owners``) before a second frame of any."""
    shuffled = rng.permutation(len(owners))
    if kind == FP or len(owners) <= per_group:
        return shuffled[:per_group]
    seen: set[object] = set()
    first: list[int] = []
    rest: list[int] = []
    for k in shuffled:
        (rest if owners[k] in seen else first).append(k)
        seen.add(owners[k])
    return np.asarray((first + rest)[:per_group])


def _case(kind: str, r: Any) -> FailureCase:
    return FailureCase(kind=kind, clip_id=str(r.clip_id), frame=int(r.frame), cls=str(r.cls), bin=str(r.bin),
                       box=(float(r.x), float(r.y), float(r.w), float(r.h)), distance_m=float(r.distance_m),
                       object_key=int(r.object))


def _bin_order(edges: Sequence[float]) -> list[str]:
    from omnibench.evaluation.detection_rate import bin_labels

    return list(bin_labels(edges))
