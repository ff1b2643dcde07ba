"""Detection rate per class and ground-distance bin, frame- and object-level (spec §7.1; [P] Fig. 16).

RECON definitions ([P] gives values only in its figure; register items 11 and 12):

* a ground-truth *instance* is (object, frame) of a reported class; its bin is that of its
  ground-truth distance (``[0, 5), [5, 10), ..., [30, 35)`` m by default, ``>=35`` beyond
  the last edge, ``unknown`` without a distance); ``all`` pools every bin and every
  reported class respectively;
* frame-level ``DR = detected instances / instances``; an instance is detected if it is
  matched one-to-one, or satisfied through the [P] group rule when enabled;
* object-level: an object counts as detected in a bin if detected in at least
  ``object_fraction`` of its frames in that bin; ``DR = detected objects / objects``;
* 95 % intervals over objects (:mod:`omnibench.evaluation.intervals`), because the frames of
  one object are not independent: a bootstrap of objects at frame level, the exact binomial
  interval at object level, none below ``MIN_UNITS`` objects.

The per-object counts (object, class, bin, instances, detected) are what a job keeps,
so a run pools objects of all its clips before resampling.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from omnibench.evaluation.bootstrap import cell_rng
from omnibench.evaluation.intervals import unit_interval, units_of

ALL = "all"
UNKNOWN = "unknown"
OBJECT_COUNT_COLUMNS = ("object", "cls", "bin", "instances", "detected")


@dataclass(frozen=True, slots=True)
class RateCI:
    """A rate with its confidence interval and counts (``rate = hits / total``; NaN when ``total`` is 0).

    ``units`` is the number of independent units behind the interval (objects); ``low`` and
    ``high`` are NaN below :data:`omnibench.evaluation.intervals.MIN_UNITS` (0 in files
    written before it existed).
    """

    rate: float
    low: float
    high: float
    hits: int
    total: int
    units: int = 0


@dataclass(frozen=True, slots=True)
class DetectionRateCell:
    """Detection rate of one class x bin: ``frame`` (instances) and ``object`` (objects) level."""

    frame: RateCI
    object: RateCI


def bin_labels(edges: Sequence[float]) -> list[str]:
    """Bin names for ``edges``: ``"0-5"``, ..., ``">=35"``, ``"<e0"`` when the first edge is above 0, ``unknown``."""
    labels = [f"{a:g}-{b:g}" for a, b in zip(edges[:-1], edges[1:], strict=True)]
    below = [f"<{edges[0]:g}"] if edges[0] > 0 else []
    return below + labels + [f">={edges[-1]:g}", UNKNOWN]


def assign_bins(distance_m: np.ndarray, edges: Sequence[float]) -> np.ndarray:
    """Bin name of every distance (NaN -> ``unknown``)."""
    names = np.array(bin_labels(edges), dtype=object)
    offset = 1 if edges[0] > 0 else 0
    d = np.asarray(distance_m, dtype=float)
    idx = np.searchsorted(np.asarray(edges, dtype=float), d, side="right") - 1 + offset  # -1 below the first edge
    idx = np.where(np.isnan(d), len(names) - 1, idx)
    return names[idx]


def object_counts(gt_matches: pd.DataFrame, *, edges: Sequence[float], classes: Sequence[str], group_rule: bool,
                  object_prefix: str) -> pd.DataFrame:
    """Per (object, bin) instance and detection counts of the reported classes.

    Parameters
    ----------
    gt_matches : DataFrame
        Ground-truth match table (``object``, ``cls``, ``distance_m``, ``ignore``, ``det``,
        ``group_detected``).
    edges : sequence of float
        Distance-bin edges, metres.
    classes : sequence of str
        Reported classes.
    group_rule : bool
        Count group-rule detections as detected.
    object_prefix : str
        Prefix making object keys unique across clips (the clip id).
    """
    kept = gt_matches[~gt_matches["ignore"] & gt_matches["cls"].isin(list(classes))]
    detected = kept["group_detected"] if group_rule else kept["det"] >= 0
    df = pd.DataFrame({
        "object": object_prefix + "/" + kept["object"].astype(str),
        "cls": kept["cls"].astype(str),
        "bin": assign_bins(kept["distance_m"].to_numpy(float), edges),
        "detected": detected.to_numpy(bool).astype(np.int64),
    })
    out = df.groupby(["object", "cls", "bin"], sort=True).agg(instances=("detected", "size"),
                                                               detected=("detected", "sum")).reset_index()
    return out.astype({"instances": "int64", "detected": "int64"})[list(OBJECT_COUNT_COLUMNS)]


def detection_rates(counts: pd.DataFrame, *, edges: Sequence[float], classes: Sequence[str], object_fraction: float,
                    resamples: int, confidence: float, seed: int) -> dict[str, dict[str, DetectionRateCell]]:
    """Detection rate with bootstrap intervals for every class (and ``all``) x bin (and ``all``).

    Returns
    -------
    dict
        ``class -> bin -> DetectionRateCell``; cells without instances are left out,
        except the ``all`` bin of every reported class, always present. The bootstrap of
        a cell is seeded by ``seed`` and the cell's class, bin and level, so identical
        counts give identical intervals whatever the method label.
    """
    out: dict[str, dict[str, DetectionRateCell]] = {}
    for cls in [*classes, ALL]:
        sub = counts if cls == ALL else counts[counts["cls"] == cls]
        cells: dict[str, DetectionRateCell] = {}
        for b in [*bin_labels(edges), ALL]:
            cell = sub if b == ALL else sub[sub["bin"] == b]
            if cell.empty and b != ALL:
                continue
            per_object = cell.groupby("object", sort=True)[["instances", "detected"]].sum()
            inst = per_object["instances"].to_numpy(np.int64)
            det = per_object["detected"].to_numpy(np.int64)
            obj_hit = (det >= object_fraction * inst).astype(np.int64)
            key = f"{cls}|{b}"
            cells[b] = DetectionRateCell(
                frame=_rate(det, inst, resamples, confidence, cell_rng(seed, key + "|frame")),
                object=_rate(obj_hit, np.ones_like(obj_hit), resamples, confidence, cell_rng(seed, key + "|object")),
            )
        out[cls] = cells
    return out


def _rate(hits: np.ndarray, totals: np.ndarray, resamples: int, confidence: float, rng: np.random.Generator) -> RateCI:
    h, t = int(hits.sum()), int(totals.sum())
    low, high = unit_interval(hits, totals, resamples=resamples, confidence=confidence, rng=rng)
    return RateCI(h / t if t else float("nan"), low, high, h, t, units_of(totals))
