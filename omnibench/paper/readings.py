"""The reasonable readings under which every claim of [P] is re-decided (``docs/robustness.md``).

[P] leaves several choices of its evaluation open (how a detection is matched to an object, how
long the background model learns before frames count, whether a rate counts frames or objects,
Sec. V) and of its processing (frame rate, image width, the thresholds of its comparison
methods, Secs. IV-V). A verdict that flips under one of these equally defensible choices is
fragile, so each claim is re-decided under every reading declared here and the report shows
"holds in k of n readings" beside it.

There are two kinds of reading:

* **re-scoring** readings change only how the stored detections are scored
  (:attr:`Reading.evaluation`: overrides of the ``evaluation`` section) or which of the stored
  levels decides a claim (:attr:`Reading.level`); they need no re-run and every run makes them;
* **re-run** readings change what the detectors see or do (:attr:`Reading.clip_fps`,
  :attr:`Reading.processing_width`, :attr:`Reading.tune_thresholds`); ``configs/robustness.yaml``
  makes them, each as a run of its own.

Each reading changes one choice against the default reading (:data:`DEFAULT`), one at a time: the
grid answers "does this verdict depend on that choice?", which a full factorial grid would answer
at many times the cost without telling more about any single choice.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

#: Which stored level decides a detection-rate claim: objects ([P] Sec. V-B counts objects) or frames.
Level = Literal["object", "frame"]
#: Which false-positive rate decides [P] Table 1: [P]'s reading (fragments of a detected object are not
#: false positives) or the strict one-to-one reading.
FpRateReading = Literal["paper", "one_to_one"]
#: What a reading needs: re-scoring the stored detections, or a run of its own.
ReadingKind = Literal["rescore", "rerun"]


@dataclass(frozen=True, slots=True)
class Reading:
    """One reasonable reading of [P]'s evaluation or processing.

    Parameters
    ----------
    id : str
        Short name (``iou_0.5``), unique among :data:`READINGS`.
    title : str
        What changes, in a few words (a column heading of the grid).
    why : str
        One sentence on why the reading is as reasonable as the default.
    kind : {"rescore", "rerun"}
        Whether the stored detections are re-scored or the detectors run again.
    evaluation : mapping
        Overrides of the ``evaluation`` section (re-scoring readings).
    level : {"object", "frame"}
        The level that decides detection-rate claims.
    fp_rate : {"paper", "one_to_one"}
        The false-positive rate that decides [P] Table 1.
    clip_fps : float or None
        Frame rate the synthetic clips are rendered at (re-run).
    processing_width : int or None
        Processing width of every detector, pixels (re-run).
    tune_thresholds : bool
        Whether the comparison methods' thresholds are tuned to the proposed method's detection
        rate on a calibration clip that is never scored (re-run).
    """

    id: str
    title: str
    why: str
    kind: ReadingKind = "rescore"
    evaluation: Mapping[str, Any] = field(default_factory=dict)
    level: Level = "object"
    fp_rate: FpRateReading = "paper"
    clip_fps: float | None = None
    processing_width: int | None = None
    tune_thresholds: bool = False


#: The default reading: the run's own settings, object-level detection rates.
DEFAULT = Reading(
    "default", "the run's settings",
    "centre of the detection inside the annotated box, the configured warm-up, objects as [P] counts them")

#: Every declared reading, the default first (``docs/robustness.md`` explains each).
READINGS: tuple[Reading, ...] = (
    DEFAULT,
    Reading("box_overlap", "matching: box overlap",
            "[P] draws a detection's box over the object (Figs. 14-15); any overlap of the two boxes is the "
            "loosest reading of 'the object was detected', tolerant of boxes offset by shadows",
            evaluation={"matching": "box_overlap"}),
    Reading("iou_0.5", "matching: IoU >= 0.5",
            "the standard of detection benchmarks (PASCAL VOC, MOTChallenge), strict about box size: a reader "
            "from that field would score this way",
            evaluation={"matching": "iou", "iou_threshold": 0.5}),
    Reading("gt_margin_8", "ground-truth boxes grown by 8 px",
            "annotated boxes are tight while a foreground blob carries a shadow and a halo of a few pixels; "
            "8 px (about 0.3 m at 10 m) forgives that offset without merging neighbours",
            evaluation={"gt_margin_px": 8.0}),
    Reading("warmup_200", "warm-up: 200 frames",
            "[P] does not say how long its GMM learned before counting; 200 frames lets every model settle "
            "(20 s at 10 fps), at the cost of fewer scored frames",
            evaluation={"warmup_frames": 200}),
    Reading("frame_level", "detection rate per frame",
            "[P]'s Fig. 16 can also be read as the share of frames in which an object is detected, which "
            "weighs long-visible objects more",
            level="frame"),
    Reading("fp_one_to_one", "FP rate one-to-one",
            "[P] does not say whether a second box on a detected object is a false positive; the strict "
            "reading of detection benchmarks counts every detection beyond one per object as one",
            fp_rate="one_to_one"),
    Reading("fps_25", "clips at 25 fps", "the Ricoh Theta records at 25-30 fps and [P] processes online below "
            "25 fps (Sec. V-B); 10 fps is this project's default for speed", kind="rerun", clip_fps=25.0),
    Reading("width_640", "processing width 640 px",
            "[P] processes 640x480 frames (Sec. V-A); 1280 px is this project's default ERP width",
            kind="rerun", processing_width=640),
    Reading("tuned_thresholds", "Con1-Con3 thresholds tuned",
            "comparison methods with their default thresholds may simply be set less sensitive; tuned to the "
            "proposed method's detection rate on a calibration clip (never scored), FP rates compare at equal "
            "detection", kind="rerun", tune_thresholds=True),
)


def reading(reading_id: str) -> Reading:
    """The declared reading ``reading_id`` (``KeyError`` naming the known ones otherwise)."""
    for r in READINGS:
        if r.id == reading_id:
            return r
    raise KeyError(f"unknown reading {reading_id!r} (known: {', '.join(r.id for r in READINGS)})")


def rescoring_readings() -> tuple[Reading, ...]:
    """The readings every run makes (the default first)."""
    return tuple(r for r in READINGS if r.kind == "rescore")


def rerun_readings() -> tuple[Reading, ...]:
    """The readings that need a run of their own (``configs/robustness.yaml``)."""
    return tuple(r for r in READINGS if r.kind == "rerun")
