"""Tracking metrics: [P]'s figures, CLEAR-MOT, identity (IDF1) and HOTA, from one pass over a job's tracks (``docs/metrics.md``)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from fnmatch import fnmatchcase
from typing import TYPE_CHECKING, Any

import numpy as np

from omnibench import registry
from omnibench.evaluation import clear as clear_mod
from omnibench.evaluation import hota as hota_mod
from omnibench.evaluation.family import Direction, JobInput, Metric, MetricFamily, ReportTable, ratio
from omnibench.evaluation.ground_truth import geometry_at
from omnibench.evaluation.matching import PairScores, uses_iou
from omnibench.evaluation.notes import IDENTITY_METRICS, TRACKING_ALL_CLASSES, TRACKING_NOT_EXHAUSTIVE
from omnibench.evaluation.params import ScoringParams
from omnibench.evaluation.tracking import TrackingCounts, track_metrics

if TYPE_CHECKING:
    import pandas as pd

#: Keys of the ``clear`` mapping that are identity metrics (Ristani et al. 2016).
IDENTITY_KEYS = ("idf1", "idp", "idr", "idtp", "idfp", "idfn")
#: Sums of :class:`TrackingCounts` behind [P]'s figures and the position errors.
PAPER_SUMS = ("innovation_sum_px", "innovation_pairs", "wrong_associations", "associations", "position_sum_px",
              "position_pairs", "position_sum_m", "position_pairs_m")
#: Declared metrics that need ground-truth identities (withheld when no clip of a method has them).
IDENTITY_PATTERNS = ("tracking: matching_error_rate", "tracking: clear.*", "tracking: hota.*")
#: MOT table columns: ``(section key, title)`` of the CLEAR / identity and HOTA mappings.
CLEAR_COLUMNS = (("mota", "MOTA"), ("motp", "MOTP"), ("motp_unit", "MOTP unit"), ("idf1", "IDF1"), ("idp", "IDP"),
                 ("idr", "IDR"), ("idsw", "IDSW"), ("frag", "Frag"), ("mt", "MT"), ("pt", "PT"), ("ml", "ML"))
HOTA_COLUMNS = (("hota", "HOTA"), ("deta", "DetA"), ("assa", "AssA"), ("loca", "LocA"))
MOTP = "tracking: clear.motp"
#: Report wording of ``tracking_scope``.
SCOPE_TITLES = {"all": "all tracks", "annotated_only": "annotated objects only",
                "mixed": "annotated objects only on non-exhaustive clips"}


@dataclass(frozen=True, slots=True)
class TrackingSummary:
    """Tracking metrics (``docs/metrics.md``).

    Parameters
    ----------
    innovation_px : float
        [P]'s mean ``|p_pred - p_det|`` over associations (px).
    innovation_pairs : int
        Associations with a prediction.
    matching_error_rate : float
        Wrong associations over associations with a matched detection (RECON).
    wrong_associations, associations : int
        Its numerator and denominator.
    position_error_px, position_error_m : float
        Mean ``|p_est - GT centre|`` over matched pairs, pixels and metres (NaN without geometry).
    position_pairs, position_pairs_m : int
        Pairs behind each mean.
    clear : dict
        MOTA, MOTP (with ``motp_unit``), IDF1, IDP, IDR and the CLEAR/identity counts.
    hota : dict
        HOTA, DetA, AssA, DetRe, DetPr, AssRe, AssPr, LocA.
    skipped_clips : list of str
        Clips without ground-truth identities: only the innovation and the position errors
        count them (the matching error rate, CLEAR-MOT, identity and HOTA leave them out).
    note : str
        Why clips were skipped.
    tracking_scope : {"all", "annotated_only", "mixed"}
        Which tracks CLEAR-MOT, identity and HOTA score: every track (exhaustive annotation),
        only tracks on annotated objects (no clip is exhaustive), or each clip by its own rule.
    annotated_only_clips : list of str
        Clips scored ``annotated_only`` (annotation not exhaustive).
    dropped_predictions : int
        Track boxes (track x frame) of those clips that overlap no annotated object, left out.
    """

    innovation_px: float
    innovation_pairs: int
    matching_error_rate: float
    wrong_associations: int
    associations: int
    position_error_px: float
    position_error_m: float
    position_pairs: int
    position_pairs_m: int
    clear: dict[str, Any]
    hota: dict[str, float | None]
    skipped_clips: list[str] = field(default_factory=list)
    note: str = ""
    tracking_scope: str = "all"
    annotated_only_clips: list[str] = field(default_factory=list)
    dropped_predictions: int = 0


def _needs_identities(name: str) -> bool:
    """Whether a declared tracking metric needs ground-truth identities (:data:`IDENTITY_PATTERNS`)."""
    return any(fnmatchcase(name, p) for p in IDENTITY_PATTERNS)


@registry.metrics.register("tracking")
class Tracking(MetricFamily[TrackingSummary | None]):
    """[P]'s tracking figures, CLEAR-MOT, identity and HOTA of detector + tracker methods (docs/metrics.md).

    * [P] (RECON, ``docs/reconstructions.md#tracking-error-figures``): ``innovation_px`` is the mean innovation over
      (track, detection) associations with a prediction (the paper's 1.67 px);
      ``matching_error_rate`` the associations whose detection belongs to another
      ground-truth object than the track's majority object, over associations whose
      detection matched ground truth (the paper's 1.8 %); ``position_error_px`` / ``_m``
      the mean distance of ``p_est`` to the matched ground-truth centre (metres on the
      ground plane where the camera is calibrated).
    * CLEAR-MOT (Bernardin & Stiefelhagen 2008, motmetrics 1.4.0's event rules) and
      identity (Ristani et al. 2016): pairs may match when the configured rule accepts
      them; the distance is ``1 - IoU`` for the ``iou`` and ``box_overlap`` rules (MOTP reported
      as the mean IoU) and the centre distance in pixels otherwise (MOTP in px).
    * HOTA (Luiten et al. 2021, TrackEval 1.3.0): the similarity is the IoU for the
      ``iou`` and ``box_overlap`` rules, else ``max(0, 1 - d / tau)`` with ``tau = distance_threshold_px``
      (``max(5, 0.5 * GT diagonal)`` when None; RECON, like TrackEval's Euclidean similarity).

    Counts sum over clips (HOTA combines sequences as TrackEval does). Clips without
    ground-truth identities give the innovation and the position errors only (they need no
    identity); the matching error rate, CLEAR-MOT, identity and HOTA leave them out, with a
    note, and are withheld when no clip of a method has identities (``docs/metrics.md``). On a
    clip whose annotation is not exhaustive, tracks that overlap no annotated object (or ignore region) of their frame
    are dropped before CLEAR-MOT, identity and HOTA (``tracking_scope: annotated_only``,
    :mod:`omnibench.evaluation.tracking`): otherwise every track of an unlabelled mover would
    count as a false positive and dominate MOTA, IDF1 and HOTA.

    Parameters
    ----------
    matching : {"centre_in_box", "centre_distance", "iou", "box_overlap"}
        Matching rule of tracks to ground truth; decides the CLEAR distance, MOTP's unit and the HOTA similarity.
    iou_threshold : float
        Minimum IoU for ``iou`` matching.
    distance_threshold_px : float or None
        Centre-distance threshold and HOTA's ``tau``, px.
    warmup_frames : int
        Frames at the start of each clip that are not scored.
    """

    section = "tracking"
    order = 50
    Params = ScoringParams
    params: ScoringParams
    Summary = TrackingSummary | None
    metrics = (
        Metric("tracking: innovation_px", "lower", rel=0.05, title="mean |p_pred - p_det| (px)", fmt=".2f"),
        Metric("tracking: matching_error_rate", "lower", abs=0.01, title="matching error rate", fmt=".1%"),
        Metric("tracking: position_error_px", "lower", rel=0.05, title="position error (px)", fmt=".2f"),
        Metric("tracking: position_error_m", "lower", rel=0.05, title="position error (m)", fmt=".2f"),
        Metric("tracking: clear.mota", "higher", abs=0.01, title="MOTA", fmt=".3f"),
        Metric(MOTP, "higher", rel=0.05, title="MOTP", fmt=".3f"),
        Metric("tracking: clear.idf1", "higher", abs=0.01, title="IDF1", fmt=".3f"),
        Metric("tracking: clear.idsw", "lower", rel=0.05, title="IDSW", fmt="d"),
        Metric("tracking: hota.hota", "higher", abs=0.01, title="HOTA", fmt=".3f"),
        Metric("tracking: hota.deta", "higher", abs=0.01, title="DetA", fmt=".3f"),
        Metric("tracking: hota.assa", "higher", abs=0.01, title="AssA", fmt=".3f"),
    )
    report = ReportTable("mot", "MOT metrics", "CLEAR MOT, identity and HOTA metrics (docs/metrics.md) of each detector + "
                         "tracker pair on clips with ground-truth identities; on clips whose annotation is not "
                         "exhaustive only tracks that overlap an annotated object are scored (scope column).",
                         "mot-table",
                         "MOT metrics per detector + tracker")

    @property
    def iou_distances(self) -> bool:
        """True when the CLEAR distances are ``1 - IoU``."""
        return uses_iou(self.params.matching)

    def distances(self, scores: PairScores) -> np.ndarray:
        """The CLEAR distance matrix of one frame: ``1 - IoU`` or pixels, NaN where the pair may not match."""
        value = 1.0 - scores.computed_iou() if self.iou_distances else scores.distance_px
        return np.where(scores.valid, value, np.nan)

    def similarity(self, scores: PairScores, gt_boxes: np.ndarray) -> np.ndarray:
        """The HOTA similarity matrix in ``[0, 1]`` of one frame (rows: ``gt_boxes`` ``x, y, w, h``)."""
        if uses_iou(self.params.matching):
            return scores.computed_iou()
        if self.params.distance_threshold_px is not None:
            tau = np.full((len(gt_boxes), 1), self.params.distance_threshold_px)
        else:
            tau = np.maximum(5.0, 0.5 * np.hypot(gt_boxes[:, 2], gt_boxes[:, 3]))[:, None]
        similarity: np.ndarray = np.clip(1.0 - scores.distance_px / tau, 0.0, None)
        return similarity

    def compute(self, job: JobInput) -> TrackingCounts | None:
        """The tracking counts of a detector + tracker job (None for a detector alone).

        On a clip without identities only the innovation and the position errors (with a note).
        """
        info = job.clip.info
        if job.tracker_label is None or job.tracks is None:
            return None
        if not info.has_track_ids:
            job.notes.append(f"{info.clip_id}: tracking: {IDENTITY_METRICS}")
        counts = track_metrics(job.gt, job.tracks, job.detections, job.det_matches, job.rule, job.width, job.frames,
                               geometry=geometry_at(info, job.image_size), scorer=self,
                               annotated_only=not info.exhaustive, identities=info.has_track_ids)
        if counts.annotated_only:
            job.notes.append(f"{info.clip_id}: tracking: {TRACKING_NOT_EXHAUSTIVE} "
                             f"({counts.dropped_predictions} track boxes dropped)")
        return counts

    def combine(self, jobs: Sequence[Any]) -> TrackingSummary | None:
        """The summary of detector + tracker jobs; None for a detector alone.

        ``clear`` and ``hota`` are empty, and the matching error rate NaN, when no clip has identities.
        """
        if jobs[0].tracker_label is None:
            return None
        tracked = [j.counts[self.section] for j in jobs if j.counts[self.section] is not None]
        if not tracked:
            return None
        identified = [t for t in tracked if t.identities]
        by_clip = [(j.clip_id, j.counts[self.section]) for j in jobs if j.counts[self.section] is not None]
        skipped = [clip for clip, c in by_clip if not c.identities]
        partial = [clip for clip, c in by_clip if c.annotated_only]
        scope = "all" if not partial else ("annotated_only" if len(partial) == len(identified) else "mixed")
        s = {k: sum(getattr(t, k) for t in tracked) for k in PAPER_SUMS}
        clear: dict[str, Any] = {}
        hota: dict[str, float | None] = {}
        if identified:
            counts = clear_mod.combine([t.clear for t in identified]).summary()
            clear = {k: v for k, v in counts.items() if k not in IDENTITY_KEYS}
            clear.update({k: counts[k] for k in IDENTITY_KEYS})
            hota = hota_mod.combine(t.hota for t in identified).summary()
        return TrackingSummary(
            innovation_px=ratio(s["innovation_sum_px"], s["innovation_pairs"]), innovation_pairs=s["innovation_pairs"],
            matching_error_rate=ratio(s["wrong_associations"], s["associations"]),
            wrong_associations=s["wrong_associations"], associations=s["associations"],
            position_error_px=ratio(s["position_sum_px"], s["position_pairs"]),
            position_error_m=ratio(s["position_sum_m"], s["position_pairs_m"]),
            position_pairs=s["position_pairs"], position_pairs_m=s["position_pairs_m"], clear=clear,
            hota=hota, skipped_clips=skipped, tracking_scope=scope,
            note=f"no identities in {', '.join(skipped)}: {IDENTITY_METRICS}" if skipped else "",
            annotated_only_clips=partial, dropped_predictions=sum(t.dropped_predictions for t in tracked))

    def withheld(self, summary: Any, tracker: str | None) -> list[tuple[str, str]]:
        """The identity metrics (matching error, CLEAR-MOT, HOTA) of a method none of whose clips has identities;
        the HOTA numbers that nothing scored defines (:func:`omnibench.evaluation.hota.absence_reason`)."""
        if summary is None:
            return []
        if not summary.clear:
            return [(m.name, IDENTITY_METRICS) for m in self.metrics if _needs_identities(m.name)]
        return [(name, reason) for name, reason in _absent(summary) if self.spec_for(name) is not None]

    def values(self, summary: Any) -> list[tuple[str, float, float, float]]:
        """The declared metrics, without those :meth:`withheld` names."""
        held = {name for name, _ in self.withheld(summary, None)}
        return [v for v in super().values(summary) if not any(fnmatchcase(v[0], h) for h in held)]

    def method_notes(self, summary: TrackingSummary | None) -> list[str]:
        """Tracking metrics pool all classes; the CLEAR-MOT and HOTA numbers left absent, with the reason."""
        if summary is None:
            return []
        absent: dict[str, list[str]] = {}
        for name, reason in _absent(summary):
            absent.setdefault(reason, []).append(name.removeprefix("tracking: "))
        return [TRACKING_ALL_CLASSES, *(f"tracking: {', '.join(names)} absent: {reason}"
                                        for reason, names in absent.items())]

    def direction(self, name: str, summary: Any) -> Direction:
        """MOTP improves downwards in pixels and upwards as an IoU; the rest as declared."""
        if name == MOTP:
            unit = summary.clear.get("motp_unit") if summary is not None else None
            return "lower" if unit == "px" else "higher"
        return super().direction(name, summary)

    def table(self, methods: Sequence[Any]) -> pd.DataFrame:
        """CLEAR MOT, identity and HOTA metrics per detector + tracker (empty when no clip has identities).

        ``scope`` says which tracks they score and ``tracks left out`` how many track boxes on no
        annotated object were dropped (clips whose annotation is not exhaustive).
        """
        import pandas as pd

        rows = []
        for m in methods:
            t = m.tracking
            if m.tracker is None or t is None or not t.clear:
                continue
            row: dict[str, object] = {"method": m.label}
            row.update({title: t.clear.get(key, math.nan) for key, title in CLEAR_COLUMNS})
            row.update({title: _or_nan(t.hota.get(key)) for key, title in HOTA_COLUMNS})
            row["scope"] = SCOPE_TITLES.get(t.tracking_scope, t.tracking_scope)
            row["tracks left out"] = t.dropped_predictions
            rows.append(row)
        return pd.DataFrame(rows)


def _missing(value: Any) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def _or_nan(value: float | None) -> float:
    return math.nan if value is None else value


#: Why a CLEAR-MOT number is absent (None) although the clips have identities.
NO_OBJECTS_SCORED = "no annotated object in the scored frames"
NO_MATCHES = "no track box matched an annotated object"


def _absent(summary: TrackingSummary) -> list[tuple[str, str]]:
    """``(flat name, reason)`` of every CLEAR-MOT and HOTA number of ``summary`` that is None."""
    if not summary.clear:
        return []
    out = []
    no_objects = summary.clear.get("gt", 0) == 0
    nothing = no_objects and summary.clear.get("predictions", 0) == 0
    for key in ("mota", "motp", "idf1", "precision", "recall", "switch_ratio"):
        if key in summary.clear and _missing(summary.clear[key]):
            reason = (hota_mod.NOTHING_SCORED if nothing else
                      NO_OBJECTS_SCORED if no_objects and key != "motp" else NO_MATCHES)
            out.append((f"tracking: clear.{key}", reason))
    hota_reason = hota_mod.absence_reason(summary.hota)
    if hota_reason is not None:
        out += [(f"tracking: hota.{key}", hota_reason) for key, value in summary.hota.items() if value is None]
    return out
