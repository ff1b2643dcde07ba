"""What ``omnibench clips inspect`` reports about a clip (``docs/formats.md``).

:func:`summarize` counts the ground truth of a clip without decoding frames: objects per
canonical class (instances = object-frames, tracks = distinct ids), per ground-distance
bin when distances are known (5 m bins, ``docs/metrics.md`` / ``docs/reconstructions.md#distance-bins``),
and ERP boxes that cross the seam (kept whole, ``x + w > W``).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

from omnibench.clips.model import CANONICAL_CLASSES, Clip

DEFAULT_BIN_M = 5.0

#: What ``inspect`` says of a clip without track ids (what is and is not scored there: ``docs/metrics.md``).
NO_IDS = ("no (identity metrics and object-level rates are not computed; detection-rate intervals resample blocks "
          "of consecutive frames)")


@dataclass(frozen=True)
class ClipSummary:
    """Counts describing a clip.

    Parameters
    ----------
    instances, tracks, ignored : dict of str to int
        Per canonical class: object-frames, distinct track ids of scored (not ignored) objects,
        ignored object-frames.
    annotated_frames : int
        Frames with at least one object.
    distance_bins : dict of str to int
        Object-frames per distance bin (``"0-5 m"`` ...), plus ``"unknown"``.
    seam_crossing : int
        ERP boxes with ``x + w > W`` (0 for perspective clips).
    """

    instances: dict[str, int]
    tracks: dict[str, int]
    ignored: dict[str, int]
    annotated_frames: int
    distance_bins: dict[str, int] = field(default_factory=dict)
    seam_crossing: int = 0


def summarize(clip: Clip, bin_m: float = DEFAULT_BIN_M) -> ClipSummary:
    """Count the ground truth of ``clip`` (see :class:`ClipSummary`)."""
    instances: Counter[str] = Counter()
    ignored: Counter[str] = Counter()
    ids: dict[str, set[int]] = {}
    bins: Counter[int] = Counter()
    unknown = 0
    seam = 0
    width = clip.info.ref_size[0]
    for objs in clip.ground_truth.values():
        for o in objs:
            instances[o.cls] += 1
            if o.ignore:
                ignored[o.cls] += 1
            if o.track_id is not None and not o.ignore:
                ids.setdefault(o.cls, set()).add(o.track_id)
            if o.distance_m is None:
                unknown += 1
            else:
                bins[int(math.floor(o.distance_m / bin_m))] += 1
            if clip.info.periodic and o.box.crosses_seam(width):
                seam += 1
    order = [c for c in CANONICAL_CLASSES if instances[c]]
    distance_bins = {f"{k * bin_m:g}-{(k + 1) * bin_m:g} m": bins[k] for k in sorted(bins)}
    if bins and unknown:
        distance_bins["unknown"] = unknown
    return ClipSummary(
        instances={c: instances[c] for c in order},
        tracks={c: len(ids.get(c, ())) for c in order},
        ignored={c: ignored[c] for c in order if ignored[c]},
        annotated_frames=sum(1 for objs in clip.ground_truth.values() if objs),
        distance_bins=distance_bins,
        seam_crossing=seam,
    )


def describe(clip: Clip, summary: ClipSummary) -> list[str]:
    """Human-readable lines for ``clips inspect``."""
    info = clip.info
    start, stop = info.scored_range
    lines = [
        f"clip        {info.clip_id}",
        f"source      {info.source}",
        f"frames      {info.num_frames}",
        f"size        {info.frame_size[0]}x{info.frame_size[1]}"
        + (f" (boxes refer to {info.ref_size[0]}x{info.ref_size[1]})" if info.ref_size != info.frame_size else ""),
        f"fps         {info.fps:.2f}",
        f"projection  {info.projection}" + (" (x periodic)" if info.periodic else ""),
        f"evaluated   frames {start + 1}-{stop} (1-based, inclusive; 0-based [{start}, {stop}))"
        + ("" if info.evaluated_frames else ", all frames"),
        f"scored      {stop - start} of {info.num_frames} frames"
        + ("" if (start, stop) == (0, info.num_frames) else
           f" (frames {', '.join(_unscored(start, stop, info.num_frames))} are not scored)"),
        f"exhaustive  {'yes' if info.exhaustive else 'no (false-positive metrics are not computed)'}",
        f"track ids   {'yes' if info.has_track_ids else NO_IDS}",
        f"label masks {'yes' if clip.label_mask is not None else 'no'}"
        + (f"; ROI {100.0 * (clip.roi > 0).mean():.1f} % of the frame" if clip.roi is not None else ""),
        f"camera      {_camera(info.camera)}",
        f"annotated   {summary.annotated_frames} frames",
        "objects     " + (", ".join(
            f"{cls}: {n} boxes" + (f" in {summary.tracks[cls]} track{'' if summary.tracks[cls] == 1 else 's'}"
               if info.has_track_ids else "")
            + (f" ({summary.ignored[cls]} ignored)" if cls in summary.ignored else "")
            for cls, n in summary.instances.items()) or "none"),
    ]
    if summary.distance_bins:
        lines.append("distance    " + ", ".join(f"{k}: {v}" for k, v in summary.distance_bins.items()))
    else:
        lines.append("distance    unknown for every object")
    if info.periodic:
        lines.append(f"seam        {summary.seam_crossing} boxes cross the left/right seam (kept whole, x + w > "
                     f"{info.ref_size[0]})")
    return lines


def _unscored(start: int, stop: int, num_frames: int) -> list[str]:
    """The 1-based inclusive runs of frames outside ``[start, stop)``."""
    runs = [(1, start)] if start > 0 else []
    runs += [(stop + 1, num_frames)] if stop < num_frames else []
    return [f"{a}" if a == b else f"{a}-{b}" for a, b in runs]


def _camera(camera) -> str:
    """One-line description of a camera block (height, lens model, perspective or fisheye calibration)."""
    parts = []
    if camera.get("height_m") is not None:
        parts.append(f"height {camera['height_m']} m")
    if isinstance(camera.get("lens"), dict):
        parts.append(f"lens {camera['lens'].get('model', 'default')}")
    if isinstance(camera.get("perspective"), dict):
        parts.append("perspective " + ", ".join(f"{k} {v}" for k, v in camera["perspective"].items()))
    if isinstance(camera.get("fisheye"), dict):
        parts.append("fisheye " + ", ".join(f"{k} {v}" for k, v in camera["fisheye"].items()))
    return "; ".join(parts) if parts else "uncalibrated (distances unknown unless annotated)"
