"""What each reading of [P] changes: the evaluation settings of a re-scoring reading, the config of a re-run reading.

Pure functions of the run's config and a :class:`~omnibench.paper.readings.Reading`
(``docs/robustness.md``); :mod:`omnibench.runner.readings` runs what they return. Every change
is listed as a :class:`~omnibench.paper.reading_record.Change` (key path, the run's value, the
reading's) and every entry a reading cannot change as an
:class:`~omnibench.paper.reading_record.Unchanged` with the reason, so ``readings.json`` says
exactly what differed.

Rules (RECON; [P] gives none of them):

* ``clip_fps``: every synthetic clip entry is rendered at the reading's rate for the same
  seconds; counts in frames that stand for scene time follow (``evaluation.warmup_frames`` and a
  clip entry's ``frames``, scaled by the ratio of the rates and rounded), detector parameters in
  frames (a median initialisation over ``init_frames``) stay as configured, as [P]'s methods would
  run them; clips read from files keep their own rate;
* ``processing_width``: every detector whose registered parameters include ``processing_width``
  runs at the reading's width; the others are left as they are;
* a re-run reading's config makes no reading itself and writes no report (``robustness.rescore``
  false, ``report.formats`` empty): each reading changes one choice against the default.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pydantic

from omnibench.config import LoadedConfig, validate_mapping, validation_error
from omnibench.errors import OmnibenchError
from omnibench.evaluation.settings import EvaluationSettings
from omnibench.paper.reading_record import Change, Unchanged
from omnibench.paper.readings import Reading


@dataclass(frozen=True)
class DerivedConfig:
    """The config of a re-run reading with what it changed and what it could not change."""

    loaded: LoadedConfig
    changes: tuple[Change, ...]
    unchanged: tuple[Unchanged, ...]


def rescore_settings(base: EvaluationSettings, reading: Reading, where: str) -> tuple[EvaluationSettings, tuple[Change, ...]]:
    """The run's evaluation settings with the reading's overrides, validated; and the changes.

    Raises
    ------
    OmnibenchError
        When the overrides are not valid evaluation settings (naming ``where``).
    """
    current = base.model_dump(mode="json")
    try:
        settings = EvaluationSettings.model_validate({**current, **dict(reading.evaluation)})
    except pydantic.ValidationError as exc:
        raise validation_error(exc, f"{where}: reading {reading.id}", EvaluationSettings) from None
    changes = tuple(Change(f"evaluation.{k}", current.get(k), settings.model_dump(mode="json")[k])
                    for k in reading.evaluation)
    return settings, changes


def raw_config(loaded: LoadedConfig) -> dict[str, Any]:
    """The run's config as a mapping to derive a reading's config from (JSON values, a fresh copy)."""
    return loaded.config.model_dump(mode="json")


def sub_config(loaded: LoadedConfig, raw: dict[str, Any], suffix: str) -> LoadedConfig:
    """``raw`` validated as the config of a run inside the run directory: named ``<name>.<suffix>``, no reading of
    its own, no report (module docstring)."""
    raw = {**raw, "name": f"{loaded.name}.{suffix}", "robustness": {"rescore": False, "readings": []},
           "report": {**raw.get("report", {}), "formats": []}}
    if raw.get("sweep") is None:
        raw.pop("sweep", None)
    return validate_mapping(raw, source=loaded.source, base_dir=loaded.base_dir, references=loaded.references)


def rerun_config(loaded: LoadedConfig, reading: Reading) -> DerivedConfig:
    """The config of the re-run reading ``reading`` (``clip_fps`` or ``processing_width``; module docstring).

    Raises
    ------
    OmnibenchError
        When the reading changes nothing in this config (no synthetic clip, no detector with a
        processing width), or is not one of these two kinds.
    """
    raw = raw_config(loaded)
    if reading.clip_fps is not None:
        changes, unchanged = _at_fps(loaded, raw, float(reading.clip_fps))
        nothing = "no synthetic clip to render at another frame rate"
    elif reading.processing_width is not None:
        changes, unchanged = _at_width(loaded, raw, int(reading.processing_width))
        nothing = "no detector takes a processing_width"
    else:
        raise OmnibenchError(loaded.source, f"reading {reading.id} is neither a frame-rate nor a width reading")
    if not changes:
        raise OmnibenchError(f"{loaded.source}: reading {reading.id}", nothing)
    return DerivedConfig(sub_config(loaded, raw, reading.id), tuple(changes), tuple(unchanged))


def _at_fps(loaded: LoadedConfig, raw: dict[str, Any], fps: float) -> tuple[list[Change], list[Unchanged]]:
    from omnibench.clips.synth.presets import scene_for

    changes: list[Change] = []
    unchanged: list[Unchanged] = []
    rates: set[float] = set()
    for i, clip in enumerate(loaded.config.clips):
        if not clip.synthetic:
            unchanged.append(Unchanged(f"clips[{i}]", "read from files: its frame rate is that of the recording"))
            continue
        scene = str(loaded.resolve_path(clip.synthetic)) if clip.synthetic.endswith((".yaml", ".yml")) \
            else clip.synthetic
        base = float(clip.fps or scene_for(scene).fps)
        rates.add(base)
        raw["clips"][i]["fps"] = fps
        changes.append(Change(f"clips[{i}].fps", base, fps))
        if clip.frames is not None:
            frames = max(1, round(clip.frames * fps / base))
            raw["clips"][i]["frames"] = frames
            changes.append(Change(f"clips[{i}].frames", clip.frames, frames))
    warmup = loaded.config.evaluation.warmup_frames
    if len(rates) == 1:
        scaled = round(warmup * fps / rates.pop())
        raw["evaluation"]["warmup_frames"] = scaled
        changes.append(Change("evaluation.warmup_frames", warmup, scaled))
    elif rates:
        unchanged.append(Unchanged("evaluation.warmup_frames", f"the synthetic clips have different frame rates "
                                   f"({', '.join(f'{r:g}' for r in sorted(rates))} fps): one warm-up in frames cannot "
                                   "keep the seconds of all"))
    unchanged.append(Unchanged("detectors", "parameters counted in frames (initialisation, history) are as configured"))
    return changes, unchanged


def _at_width(loaded: LoadedConfig, raw: dict[str, Any], width: int) -> tuple[list[Change], list[Unchanged]]:
    from omnibench import registry

    changes: list[Change] = []
    unchanged: list[Unchanged] = []
    for i, det in enumerate(loaded.config.detectors):
        names = [p.name for p in registry.detectors.get(det.name).params]
        if "processing_width" not in names:
            unchanged.append(Unchanged(f"detectors[{i}]", f"{det.display_label} ({det.name}) takes no processing_width"))
            continue
        raw["detectors"][i]["params"]["processing_width"] = width
        changes.append(Change(f"detectors[{i}].params.processing_width", det.params.get("processing_width"), width))
    return changes, unchanged


def relative(path: Path, run_dir: Path) -> str:
    """``path`` relative to the run directory, with ``/`` separators (the paths of ``readings.json``)."""
    return Path(path).relative_to(run_dir).as_posix()
