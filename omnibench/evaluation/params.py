"""Evaluation parameters that several metric families share, each declared once with its bounds (``docs/config.md``).

A metric family's ``Params`` model inherits the pieces it uses, so a parameter such as
``classes`` or ``bootstrap`` has one type, one default and one description wherever it
appears; :mod:`omnibench.evaluation.settings` composes the families' models into the
``evaluation`` section of a config.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, Strict

from omnibench import registry
from omnibench.clips.limits import MAX_BOX_PX, MAX_CLIP_FRAMES, MAX_SEED
from omnibench.evaluation.choices import DEFAULT_MATCHING, MatchingName

#: Most bootstrap resamples: 100 times the default (a run's bootstrap time grows linearly with it; 1e9 would not end).
MAX_BOOTSTRAP = 100_000
#: Largest pixel distance or margin (the bound of every box value, :data:`omnibench.clips.limits.MAX_BOX_PX`).
MAX_PX = MAX_BOX_PX

#: The last metadata of every number of the parameter models (``Annotated[int, Field(ge=..., le=...), NUMBER]``:
#: after the bounds, so that the JSON Schema shows them): ``true`` is not 1 (:data:`omnibench.registry.NUMBER`).
NUMBER = registry.NUMBER
#: A flag of the parameter models: ``1`` or ``"yes"`` is not ``true``.
StrictBool = Annotated[bool, Strict()]

#: Classes an evaluation may report (the canonical classes of ``omnibench.clips.model``).
ClassName = Literal["vehicle", "pedestrian", "cyclist", "wheelchair", "other"]


class Parameters(BaseModel):
    """Base of every parameter model: unknown keys and non-finite numbers (``.inf``, ``.nan``) are errors."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class ScoringParams(Parameters):
    """What every score depends on: the matching rule and the frames that are scored (``docs/metrics.md``).

    Parameters
    ----------
    matching : {"centre_in_box", "centre_distance", "iou", "box_overlap"}
        Detection to ground-truth matching rule, one-to-one by Hungarian assignment
        (``box_overlap``: the boxes overlap at all, IoU > 0; ``docs/metrics.md``, Matching).
    iou_threshold : float
        Minimum IoU for ``iou`` matching.
    distance_threshold_px : float or None
        Maximum centre distance for ``centre_distance`` (at most :data:`MAX_PX`); None = ``max(5, 0.5 * GT
        diagonal)``.
    warmup_frames : int
        Frames at the start of each clip that are not scored (background learning), RECON; at most
        :data:`~omnibench.clips.limits.MAX_CLIP_FRAMES`.
    gt_margin_px : float
        Every ground-truth box is grown by this many pixels of the processed image on each side
        before matching, whatever the rule (clipped to the image vertically, periodic across the ERP
        seam; the object's distance is unchanged): annotated boxes are tight, a foreground blob
        carries a shadow and a halo ([P] Sec. V-A; :func:`omnibench.evaluation.ground_truth.grow_boxes`).
    """

    matching: MatchingName = Field(DEFAULT_MATCHING, description="matching rule of detections and tracks to ground truth")
    iou_threshold: Annotated[float, Field(gt=0, le=1), NUMBER] = Field(0.5, description="minimum IoU for iou matching")
    distance_threshold_px: Annotated[float, Field(gt=0, le=MAX_PX), NUMBER] | None = Field(
        None, description="maximum centre distance (px) for centre_distance; None = max(5, 0.5 * GT diagonal)")
    warmup_frames: Annotated[int, Field(ge=0, le=MAX_CLIP_FRAMES), NUMBER] = Field(
        50, description="frames at the start of each clip not scored")
    gt_margin_px: Annotated[float, Field(ge=0, le=MAX_PX), NUMBER] = Field(
        0.0, description="pixels every ground-truth box is grown by on each side before matching (0 = as annotated)")


def _reported_classes() -> list[ClassName]:
    """The classes reported by default: every canonical class but ``other``."""
    return ["vehicle", "pedestrian", "cyclist", "wheelchair"]


class ClassParams(Parameters):
    """The reported classes.

    Parameters
    ----------
    classes : list of str
        Canonical classes reported (``all`` pools them).
    """

    classes: list[ClassName] = Field(default_factory=_reported_classes, description="reported classes")


class BootstrapParams(Parameters):
    """Percentile-bootstrap intervals.

    Parameters
    ----------
    bootstrap : int
        Resamples (0 = no interval), at most :data:`MAX_BOOTSTRAP`.
    confidence : float
        Confidence level of the intervals.
    seed : int
        Seed of the bootstrap (combined with each cell's name), ``0 ..`` :data:`~omnibench.clips.limits.MAX_SEED`.
    """

    bootstrap: Annotated[int, Field(ge=0, le=MAX_BOOTSTRAP), NUMBER] = Field(
        1000, description="bootstrap resamples (0 = no interval)")
    confidence: Annotated[float, Field(gt=0, lt=1), NUMBER] = Field(0.95, description="confidence level of the intervals")
    seed: Annotated[int, Field(ge=0, le=MAX_SEED), NUMBER] = Field(0, description="seed of the bootstrap")
