"""What a clip too short for its warm-ups does not give, said in words (``docs/metrics.md``, ``notes``).

A 9-frame clip gave "No stage times were recorded" and "-" (the timing warm-up of 10 frames
left no frame to time), and con1 / con2 with ``init_frames`` 50 ran on 9 frames without
ever completing their median background. Three warm-ups can exceed a clip:

* ``evaluation.warmup_frames`` (background learning, ``docs/metrics.md``, RECON): no frame is scored;
* ``evaluation.timing_warmup_frames``: no frame is timed (no stage time, no real-time claim);
* a detector's initialisation: a parameter in :data:`INITIALISATION` (con1 / con2's
  ``init_frames``, ``docs/reconstructions.md#con1-r`` and ``#con2-r``: the median background of the first ``N0`` frames; their
  background term is empty until it is complete). RECON: the GMMs' ``history`` is not one:
  their model is used from the first frame, with learning rate ``1 / t`` while ``t <
  history`` (Zivkovic 2004), so a clip shorter than it is scored with a younger model, not an
  absent one.

:func:`short_clip_notes` gives one line for each; the runner prints them as warnings before
detection and evaluation keeps them in the method notes of ``metrics.json`` and the report.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from omnibench import registry

#: Detector parameters that count frames a detector needs before its output is complete.
INITIALISATION = {"init_frames": "the median background of its first init_frames frames"}


def initialisation_frames(detector: str, params: Mapping[str, Any]) -> dict[str, int]:
    """The :data:`INITIALISATION` parameters of a detector with their values (defaults filled in)."""
    model = registry.detectors.get(detector).model(**dict(params))
    return {name: int(getattr(model, name)) for name in INITIALISATION if name in type(model).model_fields}


def short_clip_notes(clip_id: str, frames: int, *, detector: str | None = None, detector_label: str = "",
                     detector_params: Mapping[str, Any] | None = None, warmup_frames: int = 0,
                     timing_warmup_frames: int = 0) -> list[str]:
    """One line for each warm-up that is not shorter than the ``frames`` a job runs on a clip.

    Parameters
    ----------
    clip_id : str
        The clip.
    frames : int
        Frames the job processes (the clip's length, or the config's cap).
    detector, detector_label, detector_params : str, str, mapping, optional
        Registered name, label and parameters of the job's detector (no detector note without a name).
    warmup_frames, timing_warmup_frames : int
        ``evaluation.warmup_frames`` and ``evaluation.timing_warmup_frames``.
    """
    out = []
    if warmup_frames >= frames:
        out.append(f"{clip_id}: the scoring warm-up (evaluation.warmup_frames = {warmup_frames}) is not shorter than "
                   f"the clip's {frames} frames: no frame is scored")
    if timing_warmup_frames >= frames:
        out.append(f"{clip_id}: the timing warm-up (evaluation.timing_warmup_frames = {timing_warmup_frames}) is not "
                   f"shorter than the clip's {frames} frames: no stage time is recorded (lower it to time short clips)")
    if detector is not None:
        for name, value in initialisation_frames(detector, detector_params or {}).items():
            if value >= frames:
                out.append(f"{clip_id}: {detector_label or detector} needs {INITIALISATION[name]} ({name} = {value}) "
                           f"and the clip has {frames} frames: its background is never used on this clip "
                           f"(lower {name})")
    return out
