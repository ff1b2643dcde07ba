"""The failure-case galleries of a run: one page per detector of its missed objects and false detections.

For every detector of the run, :func:`build_galleries` reads the match tables of its clips,
chooses the cases to show (:func:`omnibench.reporting.failures.failure_cases`: at most
:data:`~omnibench.reporting.failures.MAX_PER_GROUP` per kind, class and distance bin, seeded
by the run's bootstrap seed), crops them from the clips' frames
(:mod:`omnibench.reporting.crops`; each clip is read once for all detectors) and returns one
:class:`~omnibench.reporting.content.GalleryPage` per detector with a summary table. The
report writes the pages and crops into ``gallery/`` of the run (``docs/gallery.md``).
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Callable, Sequence
from concurrent.futures import Future
from dataclasses import dataclass

import numpy as np
import pandas as pd

from omnibench.camera.ground import GroundGeometry
from omnibench.camera.seam import Box
from omnibench.clips.model import Clip
from omnibench.errors import OmnibenchError
from omnibench.evaluation.ground_truth import geometry_at
from omnibench.reporting.content import Crop, CropGroup, GalleryPage
from omnibench.reporting.failures import (
    FN,
    MATCH_COLUMNS,
    MAX_PER_GROUP,
    CaseGroup,
    DistanceOf,
    FailureCase,
    failure_cases,
)
from omnibench.rundir import EvalJobEntry, RunDirectory
from omnibench.storage import safe_label

#: The folder of the galleries in a run directory.
GALLERY_DIR = "gallery"
#: Box colours of the gallery's legend (the overlay's FN and FP colours, as CSS).
LEGEND = (("#56B4E9", "missed object (FN): its ground-truth box"),
          ("#D55E00", "false detection (FP): the detection's box"))

#: The opened clip of a clip id, None when it cannot be read (a note says why).
ClipOf = Callable[[str], Clip | None]
#: ``(detector, clip id) -> (processing size, periodic)``.
Sizes = dict[tuple[str, str], tuple[tuple[int, int], bool]]


@dataclass(frozen=True)
class Galleries:
    """The pages of a run's galleries and their summary.

    Parameters
    ----------
    pages : list of GalleryPage
        One per detector, in the report's method order.
    summary : DataFrame
        Per detector: missed instances and objects, false detections, crops shown.
    notes : list of str
        Clips whose frames could not be read, and why.
    """

    pages: list[GalleryPage]
    summary: pd.DataFrame
    notes: list[str]


def page_file(detector: str) -> str:
    """The gallery page of ``detector``, relative to the run directory."""
    return f"{GALLERY_DIR}/{safe_label(detector)}.html"


def build_galleries(run: RunDirectory, detectors: Sequence[str], edges: Sequence[float], seed: int,
                    per_group: int = MAX_PER_GROUP, step: Callable[[str], None] | None = None) -> Galleries:
    """The gallery page of every detector in ``detectors`` (in that order).

    Parameters
    ----------
    run : RunDirectory
        The finished run.
    detectors : sequence of str
        Detector labels, in the order of the report.
    edges : sequence of float
        The run's distance-bin edges.
    seed : int
        Seed of the choice of cases (the run's bootstrap seed).
    per_group : int
        The most crops per (detector, kind, class, bin).
    step : callable, optional
        Called with a few words as the cases of each detector are chosen and as the crops of each clip are cut
        (the report's progress lines).
    """
    entries: dict[str, list[EvalJobEntry]] = defaultdict(list)
    for entry in run.eval_jobs():
        entries[entry.detector].append(entry)
    clips: dict[str, Clip | None] = {}
    notes: list[str] = []

    def clip_of(clip_id: str) -> Clip | None:
        if clip_id not in clips:
            try:
                clips[clip_id] = run.clip_frames(clip_id)
            except OmnibenchError as exc:
                clips[clip_id] = None
                notes.append(f"failure cases of clip {clip_id} not drawn: {exc.where}: {exc.what}")
        return clips[clip_id]

    chosen: dict[str, list[CaseGroup]] = {}
    sizes: Sizes = {}
    say = step if step is not None else (lambda what: None)
    for k, detector in enumerate(detectors, 1):
        say(f"choosing the cases of {detector} ({k}/{len(detectors)})")
        tables = []
        for entry in entries.get(detector, []):
            sizes[(detector, entry.clip_id)] = run.image_size(entry)
            tables.append((entry.clip_id, run.matches(entry, columns=MATCH_COLUMNS)))
        chosen[detector] = failure_cases(tables, edges, seed=seed, method=detector, per_group=per_group,
                                         distance_of=_distances(clip_of, sizes, detector))
    images = _crops(chosen, sizes, clip_of, say)
    pages = [_page(detector, chosen[detector], images, seed, per_group) for detector in detectors]
    summary = pd.DataFrame([_summary_row(d, chosen[d], images) for d in detectors],
                           columns=["method", "missed instances (FN)", "missed objects", "false detections (FP)",
                                    "crops shown"])
    return Galleries(pages, summary, notes)


def _distances(clip_of: ClipOf, sizes: Sizes, detector: str) -> DistanceOf:
    def distance_of(clip_id: str, boxes: np.ndarray) -> np.ndarray:
        clip = clip_of(clip_id)
        if clip is None:
            return np.full(len(boxes), math.nan)
        geometry = geometry_at(clip.info, sizes[(detector, clip_id)][0])
        if geometry is None:
            return np.full(len(boxes), math.nan)
        if isinstance(geometry, GroundGeometry) and len(boxes):  # an ERP ground: the bottom row alone, all at once
            d = np.asarray(geometry.distance_at_row(np.asarray(boxes, dtype=float)[:, 1] + boxes[:, 3] - 0.5),
                           dtype=float)
            return np.where(np.isfinite(d), d, math.nan)
        out = []
        for x, y, w, h in boxes:
            d = geometry.box_distance(Box(float(x), float(y), float(w), float(h)))
            out.append(math.nan if d is None or not math.isfinite(d) else float(d))
        return np.asarray(out, dtype=float)

    return distance_of


#: A crop's key: the detector and its case.
CropKey = tuple[str, FailureCase]
#: Where a crop's JPEG comes from: the future JPEGs of its clip's cases (:func:`clip_crops`) and its position.
CropOf = tuple[Future[list[bytes | None]], int]


def _crops(chosen: dict[str, list[CaseGroup]], sizes: Sizes, clip_of: ClipOf,
           say: Callable[[str], None]) -> dict[CropKey, CropOf]:
    """The future JPEGs of every chosen case that will have one, each clip (at each processing size) read once.

    A case has a crop when its clip opens and its frame is one of the clip's. Inside the report's worker
    processes (:func:`omnibench.reporting.figures.later.elsewhere`) each clip's crops are cut by a worker while
    the report assembles the rest; otherwise here, :data:`CROP_THREADS` clips at a time (decoding the frame
    store, the remap and the JPEG encoder release the interpreter). The crops do not depend on where or in
    which order they are cut.
    """
    from concurrent.futures import ThreadPoolExecutor

    from omnibench.reporting.figures.later import afterwards, in_processes

    wanted: dict[tuple[str, tuple[int, int], bool], list[CropKey]] = defaultdict(list)
    for detector, groups in chosen.items():
        for group in groups:
            for case in group.cases:
                size, periodic = sizes[(detector, case.clip_id)]
                wanted[(case.clip_id, size, periodic)].append((detector, case))
    opened = {key: clip_of(key[0]) for key in wanted}  # in this thread: a clip that cannot be read is noted once
    out: dict[CropKey, CropOf] = {}
    pool = None if in_processes() else ThreadPoolExecutor(CROP_THREADS)
    calls: list[tuple[Clip, tuple[int, int], bool, list[CropKey]]] = []
    try:
        for k, (key, cases) in enumerate(wanted.items(), 1):
            say(f"cutting {len(cases)} crops from clip {key[0]} ({k}/{len(wanted)})")
            clip = opened[key]
            if clip is None:
                continue
            frames = Clip(info=clip.info, open_frames=clip.open_frames)  # the frames alone go to a worker
            calls.append((frames, key[1], key[2], cases))
        # in the workers: after the figures, the clips with the most crops first (figures.later.afterwards)
        for frames, size, periodic, cases in (calls if pool is not None else
                                              sorted(calls, key=lambda call: -len(call[3]))):
            made = (pool.submit(clip_crops, frames, size, periodic, cases) if pool is not None
                    else afterwards(clip_crops, frames, size, periodic, cases))
            out.update((c, (made, k)) for k, c in enumerate(cases) if 0 <= c[1].frame < frames.info.num_frames)
    finally:
        if pool is not None:
            pool.shutdown(wait=True)
    return out


#: Clips whose crops are cut at the same time when the report has no worker processes.
CROP_THREADS = 2


def clip_crops(clip: Clip, size: tuple[int, int], periodic: bool, cases: list[CropKey]) -> list[bytes | None]:
    """The JPEGs of ``cases`` of one clip at one processing size, in their order: each frame read once, only the
    crops converted. A case whose frame is not one of the clip's has None."""
    from omnibench.reporting.crops import crop_patch, crop_window, jpeg  # OpenCV and the converter: where cut
    from omnibench.reporting.frames import regions_at

    by_frame: dict[int, list[int]] = defaultdict(list)
    for k, (_, case) in enumerate(cases):
        by_frame[case.frame].append(k)
    shape = (size[1], size[0])
    windows = {frame: [crop_window(cases[k][1], shape, periodic) for k in at] for frame, at in by_frame.items()}
    out: list[bytes | None] = [None] * len(cases)
    for index, patches in regions_at(clip, size, windows):
        for k, patch in zip(by_frame[index], patches, strict=True):
            out[k] = jpeg(crop_patch(patch, cases[k][1]), clip.info.clip_id)
    return out


class CropLater(Crop):
    """A crop cut elsewhere: its JPEG waits for the cut of its clip when first read (:func:`_crops`)."""

    _made: CropOf

    def __init__(self, file: str, caption: str, made: CropOf) -> None:
        object.__setattr__(self, "file", file)
        object.__setattr__(self, "caption", caption)
        object.__setattr__(self, "_made", made)

    @property
    def jpeg(self) -> bytes:
        """The encoded image."""
        future, k = self._made
        data: bytes | None = future.result()[k]
        if data is None:
            raise OmnibenchError(self.file, "the crop's frame was not read from its clip")
        return data


def _page(detector: str, groups: list[CaseGroup], images: dict[CropKey, CropOf], seed: int,
          per_group: int) -> GalleryPage:
    folder = f"{GALLERY_DIR}/{safe_label(detector)}"
    kinds = []
    for kind, section_id, heading in ((FN, "missed", "Missed objects (FN)"),
                                      ("fp", "false", "False detections (FP)")):
        blocks = []
        for group in (g for g in groups if g.kind == kind):
            gid = f"{kind}-{safe_label(group.cls)}-{safe_label(group.bin)}"
            crops = tuple(CropLater(f"{folder}/{gid}-{k}.jpg", _caption(case), images[(detector, case)])
                          for k, case in enumerate(group.cases) if (detector, case) in images)
            blocks.append(CropGroup(gid, _heading(group, len(crops)), crops))
        kinds.append((section_id, heading, tuple(blocks)))
    intro = (f"Failure cases of {detector} on the scored frames of every clip it ran on, grouped by class and "
             f"distance bin ([P] Sec. V-B's bins): at most {per_group} per group, chosen with seed {seed} (distinct "
             f"objects first), each crop {4:g} times its box wide with the frame number; a false detection belongs "
             "to no object, so its group is the distance of its box alone.")
    return GalleryPage(page_file(detector), f"Failure cases: {detector}", intro, LEGEND, tuple(kinds))


def _heading(group: CaseGroup, shown: int) -> str:
    where = "distance unknown" if group.bin == "unknown" else f"{group.bin} m"
    if group.kind == FN:
        return (f"{group.cls}, {where}: {group.total} missed instance{'' if group.total == 1 else 's'} of "
                f"{group.objects} "
                f"object{'' if group.objects == 1 else 's'}, {shown} shown")
    return f"{where}: {group.total} false detection{'' if group.total == 1 else 's'}, {shown} shown"


def _caption(case: FailureCase) -> str:
    where = "distance unknown" if not math.isfinite(case.distance_m) else f"{case.distance_m:.1f} m"
    return f"{case.clip_id}, frame {case.frame}, {where}"


def _summary_row(detector: str, groups: list[CaseGroup],
                 images: dict[CropKey, CropOf]) -> dict[str, object]:
    fn = [g for g in groups if g.kind == FN]
    fp = [g for g in groups if g.kind != FN]
    shown = sum(1 for g in groups for c in g.cases if (detector, c) in images)
    return {"method": detector, "missed instances (FN)": sum(g.total for g in fn),
            "missed objects": sum(g.objects for g in fn), "false detections (FP)": sum(g.total for g in fp),
            "crops shown": shown}
