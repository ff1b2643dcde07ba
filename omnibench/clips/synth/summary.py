"""Objects per class and per 5 m distance bin (``omnibench generate --summary``).

An object counts once per class (distinct track ids) and once in every distance bin where
it appears in at least one frame without ``ignore``. Counts of several clips add up (track
ids are per clip), which is how the sunny and cloudy configs reach their totals.
:func:`density` gives the traffic density of one clip ([P] Sec. V-A: "not very crowded").
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from omnibench.clips.model import GroundTruthObject

BIN_M = 5.0
MAX_BINNED_M = 35.0
CLASSES = ("vehicle", "pedestrian", "cyclist", "wheelchair")


def bin_labels() -> list[str]:
    """Column names: ``0-5``, ``5-10`` ... ``30-35`` and ``>=35``."""
    edges = [int(i * BIN_M) for i in range(int(MAX_BINNED_M / BIN_M) + 1)]
    return [f"{a}-{b}" for a, b in zip(edges[:-1], edges[1:], strict=True)] + [f">={int(MAX_BINNED_M)}"]


def summarise(ground_truth: Mapping[int, Iterable[GroundTruthObject]]) -> dict[str, dict[str, int]]:
    """Distinct objects per class (``total``) and per distance bin, for one clip."""
    labels = bin_labels()
    seen: dict[str, dict[str, set[int]]] = {c: {b: set() for b in ["total", *labels]} for c in CLASSES}
    for objects in ground_truth.values():
        for o in objects:
            if o.ignore or o.cls not in seen or o.track_id is None:
                continue
            seen[o.cls]["total"].add(o.track_id)
            if o.distance_m is not None:
                b = min(int(o.distance_m // BIN_M), len(labels) - 1)
                seen[o.cls][labels[b]].add(o.track_id)
    return {c: {b: len(ids) for b, ids in bins.items()} for c, bins in seen.items()}


def add_summaries(parts: Iterable[Mapping[str, Mapping[str, int]]]) -> dict[str, dict[str, int]]:
    """Sum per-clip summaries (distinct objects of different clips are different objects)."""
    out: dict[str, dict[str, int]] = {}
    for part in parts:
        for cls, bins in part.items():
            row = out.setdefault(cls, {})
            for b, n in bins.items():
                row[b] = row.get(b, 0) + n
    return out


def format_summary(summary: Mapping[str, Mapping[str, int]]) -> str:
    """A plain-text table: one row per class, ``total`` then the distance bins (metres)."""
    columns = ["total", *bin_labels()]
    width = max(7, *(len(c) + 1 for c in columns))
    lines = ["class".ljust(12) + "".join(c.rjust(width) for c in columns)]
    for cls in CLASSES:
        row = summary.get(cls, {})
        lines.append(cls.ljust(12) + "".join(str(row.get(c, 0)).rjust(width) for c in columns))
    return "\n".join(lines)


def density(ground_truth: Mapping[int, Iterable[GroundTruthObject]], num_frames: int, fps: float) -> dict[str, float]:
    """Traffic density of one clip (objects without ``ignore``).

    Returns
    -------
    dict
        ``objects`` (distinct track ids) and ``objects_per_min`` over the clip's length;
        ``units_per_min``: the same counting a walking group once ([P] Sec. V-A counts "such
        clusters as a pedestrian"); ``entering_per_min``: objects first annotated after frame 0
        per minute, the rate a long video's count per minute tends to (a short clip also holds
        the objects already present at its start); ``boxes_per_frame``: annotated boxes per frame.
    """
    minutes = num_frames / fps / 60.0
    first: dict[int, int] = {}
    group: dict[int, int | None] = {}
    boxes = 0
    for frame in sorted(ground_truth):
        for o in ground_truth[frame]:
            if o.track_id is None:
                continue
            first.setdefault(o.track_id, frame)
            if o.ignore:
                continue
            boxes += 1
            group[o.track_id] = o.group_id
    units = sum(1 for g in group.values() if g is None) + len({g for g in group.values() if g is not None})
    entering = sum(1 for t in group if first[t] > 0)
    return {"objects": float(len(group)), "objects_per_min": len(group) / minutes, "units_per_min": units / minutes,
            "entering_per_min": entering / minutes, "boxes_per_frame": boxes / num_frames}


def format_density(d: Mapping[str, float]) -> str:
    """One line: objects per minute (all, groups once, entering) and boxes per frame."""
    return (f"objects: {d['objects']:.0f} = {d['objects_per_min']:.1f} per minute of clip "
            f"(walking groups counted once: {d['units_per_min']:.1f}; entering during the clip: "
            f"{d['entering_per_min']:.1f}); {d['boxes_per_frame']:.1f} boxes per frame")
