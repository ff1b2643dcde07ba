"""Detection rate per class and ground-distance bin, frame- and object-level (``docs/metrics.md``; [P] Fig. 16).

RECON definitions ([P] gives values only in its figure; ``docs/reconstructions.md#distance-bins``, ``docs/reconstructions.md#frame-and-object-level``):

* a ground-truth *instance* is (object, frame) of a reported class; its bin is that of its
  ground-truth distance (``[0, 5), [5, 10), ..., [30, 35)`` m by default, ``>=35`` beyond
  the last edge, ``unknown`` without a distance); ``all`` pools every bin and every
  reported class respectively;
* frame-level ``DR = detected instances / instances``; an instance is detected if it is
  matched one-to-one, or satisfied through the [P] group rule when enabled;
* object-level: an object counts as detected in a bin if detected in at least
  ``object_fraction`` of its frames in that bin; ``DR = detected objects / objects``;
* 95 % intervals over objects (:mod:`omnibench.evaluation.intervals`), because the frames of
  one object are not independent, and over clips when a run has at least ``MIN_CLUSTERS`` of
  them, because the objects of one scene are not independent either: the two-stage bootstrap
  of clips and their objects at both levels; with fewer clips a bootstrap of objects at frame
  level and the exact binomial interval at object level; none below ``MIN_UNITS`` objects;
* on a clip without track ids (every box its own "object") the units are blocks of
  consecutive frames instead (:mod:`omnibench.evaluation.units`, RECON), and its instances
  count at frame level only: an object-level rate needs objects (``docs/metrics.md``).

The per-unit counts (clip, unit key, unit kind, class, bin, instances, detected) are what a
job keeps, so a run pools the units of all its clips, grouped by clip, before resampling.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from omnibench.evaluation.bins import bins_of
from omnibench.evaluation.bootstrap import RngSource, lazy_cell_rng
from omnibench.evaluation.codes import sorted_codes
from omnibench.evaluation.intervals import UNITS, IntervalKind, checked_kind, rate_interval
from omnibench.evaluation.units import OBJECT, unit_keys

if TYPE_CHECKING:
    import pandas as pd

    from omnibench.evaluation.paired import UnitCounts

ALL = "all"
UNKNOWN = "unknown"
OBJECT_COUNT_COLUMNS = ("clip", "object", "unit", "cls", "bin", "instances", "detected")
#: Columns that identify a unit of :data:`OBJECT_COUNT_COLUMNS` (its clip, key and kind).
UNIT_COLUMNS = ["clip", "object", "unit"]


@dataclass(frozen=True, slots=True)
class RateCI:
    """A rate with its confidence interval and counts (``rate = hits / total``; NaN when ``total`` is 0).

    ``units`` is the number of independent units behind the interval (objects, and blocks of
    frames of clips without track ids); ``low`` and ``high`` are NaN below
    :data:`omnibench.evaluation.intervals.MIN_UNITS` (0 in files written before it existed).
    ``frame_blocks`` is how many of those units are blocks of frames
    (:mod:`omnibench.evaluation.units`; 0 when every unit is an object). ``clusters`` is the
    number of clips the units come from (0 in files written before it existed) and
    ``interval`` how the interval was made (:data:`omnibench.evaluation.intervals.IntervalKind`):
    ``clustered`` (clips and their units resampled, at least ``MIN_CLUSTERS`` clips),
    ``units`` (over the units of fewer clips: no scene-to-scene variance in it; also what
    files written before it existed read) or ``none`` (no interval; always when ``low`` or
    ``high`` is NaN).
    """

    rate: float
    low: float
    high: float
    hits: int
    total: int
    units: int = 0
    frame_blocks: int = 0
    clusters: int = 0
    interval: IntervalKind = UNITS

    def __post_init__(self) -> None:
        object.__setattr__(self, "interval", checked_kind(self.interval, self.low, self.high))


def unit_name(rc: RateCI) -> str:
    """What the units of a rate are, for ``n = ...`` texts: ``object``, ``frame block``, or ``unit`` when mixed."""
    if not rc.frame_blocks:
        return "object"
    return "frame block" if rc.frame_blocks == rc.units else "unit"


@dataclass(frozen=True, slots=True)
class DetectionRateCell:
    """Detection rate of one class x bin: ``frame`` (instances) and ``object`` (objects) level."""

    frame: RateCI
    object: RateCI

    @property
    def object_level_withheld(self) -> bool:
        """True when the cell has instances but no object with a real identity (clips without track ids only)."""
        return self.object.total == 0 and self.frame.total > 0 and self.frame.frame_blocks > 0


def bin_labels(edges: Sequence[float]) -> list[str]:
    """Bin names for ``edges``: ``"0-5"``, ..., ``">=35"``, ``"<e0"`` when the first edge is above 0, ``unknown``.

    The finite bins are named by :attr:`omnibench.evaluation.bins.DistanceBin.label`.
    """
    labels = [b.label for b in bins_of(edges)]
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


#: The columns of a ground-truth match table that :func:`object_counts` reads (select them before filtering rows, so
#: that a filter copies only these).
OBJECT_COUNT_INPUT = ["frame", "object", "cls", "distance_m", "ignore", "det", "group_detected"]


def object_counts(gt_matches: pd.DataFrame, *, edges: Sequence[float], classes: Sequence[str], group_rule: bool,
                  object_prefix: str, block: int | None = None, first_frame: int = 0,
                  one_bin: str | None = None) -> pd.DataFrame:
    """Per (unit, bin) instance and detection counts of the reported classes.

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
        The clip id: the ``clip`` column, and the prefix making unit keys unique across clips.
    block : int or None
        Frames per unit on a clip without track ids (:func:`omnibench.evaluation.units.block_frames`);
        None: the units are the objects.
    first_frame : int
        First scored frame (blocks are counted from it).
    one_bin : str or None
        Count every instance in this one bin instead of its distance bin (the states reported over all distances).

    Returns
    -------
    DataFrame
        Columns :data:`OBJECT_COUNT_COLUMNS`; ``clip`` is ``object_prefix``, ``unit`` is ``object`` or ``frames``.
    """
    import pandas as pd

    gt_matches = gt_matches[OBJECT_COUNT_INPUT]
    kept = gt_matches[~gt_matches["ignore"] & gt_matches["cls"].isin(list(classes))]
    detected = kept["group_detected"] if group_rule else kept["det"] >= 0
    keys, kind = unit_keys(kept["frame"].to_numpy(np.int64), kept["object"].to_numpy(), object_prefix, block,
                           first_frame)
    if kept.empty:  # the empty table with a groupby's dtypes
        empty = pd.DataFrame({"clip": str(object_prefix), "object": keys, "unit": kind, "cls": kept["cls"].astype(str),
                              "bin": assign_bins(kept["distance_m"].to_numpy(float), edges),
                              "detected": detected.to_numpy(bool).astype(np.int64)})
        out = empty.groupby([*UNIT_COLUMNS, "cls", "bin"], sort=True).agg(
            instances=("detected", "size"), detected=("detected", "sum")).reset_index()
        out = out.astype({"instances": "int64", "detected": "int64"})[list(OBJECT_COUNT_COLUMNS)]
        if one_bin is not None:
            out = out.assign(bin=one_bin).groupby([*UNIT_COLUMNS, "cls", "bin"], as_index=False).sum()
        return out
    # One group per (object, class, bin) (clip and unit are the same for every row): each key is factorised in
    # sorted order, so the groups come out in the order a sorted pandas groupby gives them.
    obj_codes, obj_names = pd.factorize(np.asarray(keys, dtype=object), sort=True)
    cls_codes, cls_names = pd.factorize(kept["cls"].astype(str).to_numpy(dtype=object), sort=True)
    bins = assign_bins(kept["distance_m"].to_numpy(float), edges) if one_bin is None \
        else np.full(len(kept), one_bin, dtype=object)
    bin_codes, bin_names = pd.factorize(bins, sort=True)
    n_cls, n_bin = max(len(cls_names), 1), max(len(bin_names), 1)
    combined = (obj_codes.astype(np.int64) * n_cls + cls_codes) * n_bin + bin_codes
    groups, inverse = np.unique(combined, return_inverse=True)
    flags = detected.to_numpy(bool).astype(np.int64)
    text = pd.Series([""]).dtype  # the dtype pandas gives strings (what the key columns of a groupby come out as)

    def names(values: np.ndarray) -> pd.Series:
        return pd.Series(np.asarray(values, dtype=object), dtype=text)

    return pd.DataFrame({
        "clip": names(np.full(len(groups), str(object_prefix), dtype=object)),
        "object": names(np.asarray(obj_names, dtype=object)[groups // (n_cls * n_bin)]),
        "unit": names(np.full(len(groups), kind, dtype=object)),
        "cls": names(np.asarray(cls_names, dtype=object)[(groups // n_bin) % n_cls]),
        "bin": names(np.asarray(bin_names, dtype=object)[groups % n_bin]),
        "instances": np.bincount(inverse, minlength=len(groups)).astype(np.int64),
        "detected": np.bincount(inverse, weights=flags, minlength=len(groups)).astype(np.int64),
    }, columns=list(OBJECT_COUNT_COLUMNS))


def detection_rates(counts: pd.DataFrame | CountTable, *, edges: Sequence[float], classes: Sequence[str],
                    object_fraction: float, resamples: int, confidence: float,
                    seed: int) -> dict[str, dict[str, DetectionRateCell]]:
    """Detection rate with bootstrap intervals for every class (and ``all``) x bin (and ``all``).

    Parameters
    ----------
    counts : DataFrame or CountTable
        Per-unit counts (:data:`OBJECT_COUNT_COLUMNS`), or their :func:`count_table` (or a
        :meth:`CountTable.subset` of one: a table pooled once and split, as the motion states are).

    Returns
    -------
    dict
        ``class -> bin -> DetectionRateCell``; cells without instances are left out,
        except the ``all`` bin of every reported class, always present. The bootstrap of
        a cell is seeded by ``seed`` and the cell's class, bin and level, so identical
        counts give identical intervals whatever the method label. The frame level pools
        every unit (objects and blocks of frames); the object level only the objects
        (its ``total`` is 0 when the cell has none). Both resample the clips (``clip``) and
        their units when the cell's units come from at least ``MIN_CLUSTERS`` clips
        (:func:`omnibench.evaluation.intervals.rate_interval`). The same counts and settings give the same
        cells without being bootstrapped again (:data:`RECENT_RESULTS`).
    """
    table = counts if isinstance(counts, CountTable) else count_table(counts)
    key = (table.digest(), tuple(edges), tuple(classes), object_fraction, resamples, confidence, seed)
    known = _RECENT.get(key)
    if known is not None and known[0].same(table):
        return {cls: dict(cells) for cls, cells in known[1].items()}
    out = _detection_rates(table, edges=edges, classes=classes, object_fraction=object_fraction,
                           resamples=resamples, confidence=confidence, seed=seed)
    _RECENT[key] = (table, out)
    while len(_RECENT) > RECENT_RESULTS:
        _RECENT.popitem(last=False)
    return {cls: dict(cells) for cls, cells in out.items()}


#: How many results :func:`detection_rates` keeps, by their inputs: the pipelines of one detector (its trackers)
#: pool the same detection counts, so a run's combination asks for the same cells once per pipeline.
RECENT_RESULTS = 32
_RECENT: OrderedDict[tuple[object, ...], tuple[CountTable, dict[str, dict[str, DetectionRateCell]]]] = OrderedDict()


@dataclass(frozen=True, eq=False)
class CountTable:
    """The rows of a per-unit count table as whole-number codes (what :func:`detection_rates` reads of it).

    Parameters
    ----------
    unit : ndarray
        Each row's unit, an index into the units sorted by :data:`UNIT_COLUMNS` (:func:`_unit_codes`).
    unit_clip : ndarray
        Each unit's clip, an index into ``clips`` (sorted names, so the codes sort as the names do).
    unit_object : ndarray
        Each unit's kind: True for an object, False for a block of frames.
    cls, bin : ndarray
        Each row's class and bin, indices into ``cls_names`` and ``bin_names``.
    instances, detected : ndarray
        Each row's counts.
    clips, cls_names, bin_names : tuple of str
        The names the codes index.
    """

    unit: np.ndarray
    unit_clip: np.ndarray
    unit_object: np.ndarray
    cls: np.ndarray
    bin: np.ndarray
    instances: np.ndarray
    detected: np.ndarray
    clips: tuple[str, ...]
    cls_names: tuple[str, ...]
    bin_names: tuple[str, ...]

    def _arrays(self) -> tuple[np.ndarray, ...]:
        return self.unit, self.unit_clip, self.unit_object, self.cls, self.bin, self.instances, self.detected

    def subset(self, rows: np.ndarray) -> CountTable:
        """The table of the rows selected by the boolean mask ``rows`` (the units and names are kept)."""
        return replace(self, unit=self.unit[rows], cls=self.cls[rows], bin=self.bin[rows],
                       instances=self.instances[rows], detected=self.detected[rows])

    def digest(self) -> str:
        """A hash of the codes, counts and names (the key of :data:`RECENT_RESULTS`; a hit is checked by :meth:`same`)."""
        h = hashlib.blake2b(digest_size=16)
        for array in self._arrays():
            h.update(str(len(array)).encode())
            h.update(np.ascontiguousarray(array).tobytes())
        h.update("\0".join((*self.clips, "|", *self.cls_names, "|", *self.bin_names)).encode("utf-8"))
        return h.hexdigest()

    def same(self, other: CountTable) -> bool:
        """True when ``other`` holds the same rows, units and names."""
        return ((self.clips, self.cls_names, self.bin_names) == (other.clips, other.cls_names, other.bin_names)
                and all(np.array_equal(a, b) for a, b in zip(self._arrays(), other._arrays(), strict=True)))


def count_table(counts: pd.DataFrame) -> CountTable:
    """The :class:`CountTable` of per-unit counts (:data:`OBJECT_COUNT_COLUMNS`)."""
    units, unit_clip, unit_kind, clips = _unit_index(counts)
    cls_code, cls_names = sorted_codes(counts["cls"])
    bin_code, bin_names = sorted_codes(counts["bin"])
    return CountTable(unit=units, unit_clip=unit_clip, unit_object=np.asarray(unit_kind == OBJECT, dtype=bool),
                      cls=cls_code, bin=bin_code, instances=counts["instances"].to_numpy(np.int64),
                      detected=counts["detected"].to_numpy(np.int64), clips=clips, cls_names=cls_names,
                      bin_names=bin_names)


def _detection_rates(counts: pd.DataFrame | CountTable, *, edges: Sequence[float], classes: Sequence[str],
                     object_fraction: float, resamples: int, confidence: float,
                     seed: int) -> dict[str, dict[str, DetectionRateCell]]:
    """:func:`detection_rates`, computed.

    Every cell's per-unit sums come from one sort of the rows by (class, bin, unit), one by (class, unit),
    one by (bin, unit) and one by unit: sums of whole numbers, in the sorted unit order of a groupby.
    """
    table = counts if isinstance(counts, CountTable) else count_table(counts)
    labels = bin_labels(edges)
    n_cls, n_bin = len(table.cls_names), len(table.bin_names)
    # each requested class and bin as a code of the table (-1: not in it, so no rows)
    cls_at = {name: k for k, name in enumerate(table.cls_names)}
    bin_at = {name: k for k, name in enumerate(table.bin_names)}
    by_cell = _cell_sums(table, table.cls * n_bin + table.bin, n_cls * n_bin)
    by_cls = _cell_sums(table, table.cls, n_cls)
    by_bin = _cell_sums(table, table.bin, n_bin)
    every = _cell_sums(table, np.zeros(len(table.unit), dtype=np.int64), 1)
    out: dict[str, dict[str, DetectionRateCell]] = {}
    for cls in [*classes, ALL]:
        c = cls_at.get(cls, -1)
        cells: dict[str, DetectionRateCell] = {}
        for b in [*labels, ALL]:
            if b == ALL:
                part = every(0) if cls == ALL else by_cls(c)
            else:
                j = bin_at.get(b, -1)
                part = by_bin(j) if cls == ALL else by_cell(c * n_bin + j if c >= 0 and j >= 0 else -1)
                if not len(part[0]):
                    continue
            unit, inst, det = part
            clips, is_object = table.unit_clip[unit], table.unit_object[unit]
            obj_hit = (det[is_object] >= object_fraction * inst[is_object]).astype(np.int64)
            key = f"{cls}|{b}"
            frame = _rate(det, inst, clips, resamples, confidence, lazy_cell_rng(seed, key + "|frame"))
            cells[b] = DetectionRateCell(
                frame=replace(frame, frame_blocks=int(len(unit) - is_object.sum())),
                object=_rate(obj_hit, np.ones_like(obj_hit), clips[is_object], resamples, confidence,
                             lazy_cell_rng(seed, key + "|object")),
            )
        out[cls] = cells
    return out


def _cell_sums(table: CountTable, group: np.ndarray,
               n_groups: int) -> Callable[[int], tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """What gives group ``g``'s units (sorted) and their instance and detection sums, for rows grouped by ``group``."""
    n_units = len(table.unit_clip)
    keys, inverse = np.unique(group * max(n_units, 1) + table.unit, return_inverse=True)
    inverse = inverse.reshape(-1)
    inst = np.bincount(inverse, weights=table.instances, minlength=len(keys)).astype(np.int64)
    det = np.bincount(inverse, weights=table.detected, minlength=len(keys)).astype(np.int64)
    units = keys % max(n_units, 1)
    bounds = np.searchsorted(keys // max(n_units, 1), np.arange(n_groups + 1))

    def of(g: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        lo, hi = (0, 0) if g < 0 else (int(bounds[g]), int(bounds[g + 1]))
        return units[lo:hi], inst[lo:hi], det[lo:hi]

    return of


def cell_units(counts: pd.DataFrame, *, cls: str, bin_label: str, level: str,
               object_fraction: float) -> UnitCounts:
    """The per-unit counts behind one cell and level of :func:`detection_rates` (for paired comparisons).

    Frame level: each unit's detected and total instances in the cell; object level: each
    object's 1 or 0 (detected in at least ``object_fraction`` of its frames in the cell) out of 1.
    Keys are ``<object>|<unit kind>`` within the unit's clip.
    """
    from omnibench.evaluation.paired import UnitCounts

    rows = counts if cls == ALL else counts[counts["cls"] == cls]
    if bin_label != ALL:
        rows = rows[rows["bin"] == bin_label]
    if rows.empty:
        return UnitCounts.empty()
    per = rows.groupby(UNIT_COLUMNS, sort=True)[["instances", "detected"]].sum().reset_index()
    if level == "object":
        per = per[per["unit"] == OBJECT]
        hits = (per["detected"].to_numpy(np.int64) >= object_fraction * per["instances"].to_numpy(np.int64))
        hits_n, totals = hits.astype(np.int64), np.ones(len(per), np.int64)
    else:
        hits_n, totals = per["detected"].to_numpy(np.int64), per["instances"].to_numpy(np.int64)
    keys = (per["object"].astype(str) + "|" + per["unit"].astype(str)).to_numpy(str)
    return UnitCounts(per["clip"].to_numpy(str), keys, hits_n, totals)


def _unit_codes(counts: pd.DataFrame) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each row's unit as an index into the units sorted by :data:`UNIT_COLUMNS`, and each unit's clip and kind.

    One factorisation for all cells: a cell's per-unit sums are then counts of these indices, in
    the order a sorted ``groupby(UNIT_COLUMNS)`` gives (the bootstrap resamples units in that
    order, so the intervals do not depend on how the sums are taken). See :func:`_unit_index`.
    """
    code, clip_code, kinds, clips = _unit_index(counts)
    return code, np.asarray(clips, dtype=str)[clip_code] if len(code) else np.empty(0, dtype=str), kinds


def _unit_index(counts: pd.DataFrame) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[str, ...]]:
    """Each row's unit (an index into the sorted units), each unit's clip (an index into the sorted clip names) and
    kind, and the clip names.

    Each column of :data:`UNIT_COLUMNS` is factorised on its own, its codes ranked in the sorted order of its
    values, and the three codes are combined into one number per row whose order is the lexicographic order of
    the keys.
    """
    if counts.empty:
        return np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64), np.empty(0, dtype=object), ()
    levels, codes = [], []
    for column in UNIT_COLUMNS:
        code, values = sorted_codes(counts[column])
        levels.append(values)
        codes.append(code)
    n_object, n_unit = len(levels[1]), len(levels[2])
    combined = (codes[0] * n_object + codes[1]) * n_unit + codes[2]
    keys, code = np.unique(combined, return_inverse=True)
    clip_at, unit_at = UNIT_COLUMNS.index("clip"), UNIT_COLUMNS.index("unit")
    assert (clip_at, unit_at) == (0, 2)
    return (code.reshape(-1).astype(np.int64), (keys // (n_object * n_unit)).astype(np.int64),
            np.asarray(levels[2], dtype=object)[keys % n_unit], levels[0])


def _rate(hits: np.ndarray, totals: np.ndarray, clips: np.ndarray, resamples: int, confidence: float,
          rng: RngSource) -> RateCI:
    h, t = int(hits.sum()), int(totals.sum())
    ci = rate_interval(hits, totals, clips, resamples=resamples, confidence=confidence, rng=rng)
    return RateCI(h / t if t else float("nan"), ci.low, ci.high, h, t, ci.units, clusters=ci.clusters,
                  interval=ci.kind)
