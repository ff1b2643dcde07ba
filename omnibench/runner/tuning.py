"""The ``tuned_thresholds`` reading: tune the comparison methods' thresholds to the proposed method's detection rate.

Comparison methods run with their default thresholds may simply be set less sensitive than
[P]'s method; comparing false-positive rates at equal detection rates removes that choice
([P] Table 1 and Fig. 19 compare at one operating point each). The tuning, RECON:

1. a calibration run on the ``robustness.calibration`` clip only, never a scored clip (its seed
   differs from every scored synthetic clip's, checked when the config is validated and again
   here), with the target method (``robustness.tune.target``, [P]'s proposed method) and each
   comparison method at each candidate value of its tuned parameters (parameters listed together
   take the same value: Con1-R's and Con2-R's frame and background thresholds are one threshold of
   two masks), no tracker, no bootstrap (the rates need no interval);
2. for each comparison method the candidate whose detection rate is closest to the target's wins
   (:data:`RATE`: moving objects, all classes, all distances, **frame level**: one calibration clip
   holds a few dozen objects, so object-level rates move in steps of a few per cent and tie often,
   while frame-level rates rank the candidates finely); equal distances go to the value nearest the
   method's configured value, then to the first listed;
3. the reading's run is the config with those values (a value equal to the method's own is left
   unwritten, so its detect jobs are the run's, from the cache).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from omnibench.config import ComponentSpec, LoadedConfig, TuneSettings
from omnibench.errors import OmnibenchError
from omnibench.paper.reading_record import Calibration, Candidate, Change, TunedMethod
from omnibench.runner.plan import clip_refs
from omnibench.runner.reading_configs import DerivedConfig, raw_config, sub_config
from omnibench.sweeps.expand import format_value

#: The detection rate the tuning compares (moving objects, all classes, all distances, frame level).
RATE = "motion_detection_rate.moving.all.all.frame.rate"
#: What the tuning falls back to when the calibration clip carries no motion state (all objects).
RATE_ALL_OBJECTS = "detection_rate.all.all.frame.rate"
#: Two distances to the target's rate closer than this are equal (the rates are ratios of counts).
TIE = 1e-12


@dataclass(frozen=True)
class MethodCandidates:
    """The candidates of one comparison method in the calibration run: values and their entry labels."""

    label: str
    parameters: tuple[str, ...]
    default: dict[str, Any]
    values: tuple[Any, ...]
    labels: tuple[str, ...]


@dataclass(frozen=True)
class CalibrationPlan:
    """The calibration run's config and, per tuned method, its candidate entries."""

    loaded: LoadedConfig
    clip: str
    target: str
    methods: tuple[MethodCandidates, ...]


def _tune(loaded: LoadedConfig) -> TuneSettings:
    rob = loaded.config.robustness_settings
    if rob.tune is None or rob.calibration is None:
        raise OmnibenchError(f"{loaded.source}: robustness", "the tuned_thresholds reading needs calibration and tune")
    return rob.tune


def _defaults(spec: ComponentSpec, parameters: tuple[str, ...]) -> dict[str, Any]:
    """The configured value of each parameter, else its registered default."""
    from omnibench import registry

    declared = {p.name: p.default for p in registry.detectors.get(spec.name).params}
    return {p: spec.params.get(p, declared.get(p)) for p in parameters}


def candidate_label(label: str, parameters: tuple[str, ...], value: Any) -> str:
    """A candidate entry's label, as a sweep point's: ``con1[background_threshold=20,frame_threshold=20]``."""
    return f"{label}[{','.join(f'{p}={format_value(value)}' for p in sorted(parameters))}]"


def calibration_plan(loaded: LoadedConfig, suffix: str) -> CalibrationPlan:
    """The calibration run of ``tuned_thresholds`` (module docstring, step 1), named ``<name>.<suffix>``.

    Raises
    ------
    OmnibenchError
        When the calibration clip's seed is a scored synthetic clip's seed, or the section is missing.
    """
    tune = _tune(loaded)
    calibration = loaded.config.robustness_settings.calibration
    assert calibration is not None
    scored = sorted({c.seed for c in loaded.config.clips if c.synthetic})
    if calibration.synthetic and calibration.seed in scored:
        raise OmnibenchError(f"{loaded.source}: robustness.calibration.seed",
                             f"seed {calibration.seed} is also a scored clip's seed (scored: {scored})")
    specs = {d.display_label: d for d in loaded.config.detectors}
    target = specs[tune.target]
    entries: list[dict[str, Any]] = [target.model_dump(mode="json")]
    methods = []
    for label, entry in tune.methods.items():
        spec, parameters = specs[label], tuple(entry.parameters)
        labels = tuple(candidate_label(label, parameters, v) for v in entry.values)
        for value, cand in zip(entry.values, labels, strict=True):
            entries.append({"name": spec.name, "params": {**spec.params, **{p: value for p in parameters}},
                            "label": cand})
        methods.append(MethodCandidates(label, parameters, _defaults(spec, parameters), tuple(entry.values), labels))
    raw = raw_config(loaded)
    raw.update(clips=[calibration.model_dump(mode="json")], detectors=entries, trackers=[], sweep=None,
               evaluation={**raw["evaluation"], "bootstrap": 0})
    cal = sub_config(loaded, raw, suffix)
    return CalibrationPlan(cal, clip_refs(cal)[0].clip_id, tune.target, tuple(methods))


def rate_of(metrics: Any, label: str, key: str) -> float:
    """The rate named ``key`` (:data:`RATE` or :data:`RATE_ALL_OBJECTS`) of method ``label``, NaN when absent."""
    method = metrics.methods.get(label)
    if method is None:
        return math.nan
    if key == RATE:
        moving = (method.sections.get("motion_detection_rate") or {}).get("moving") or {}
        cell = moving.get("all", {}).get("all")
    else:
        cell = (method.sections.get("detection_rate") or {}).get("all", {}).get("all")
    return float(cell.frame.rate) if cell is not None and cell.frame.total else math.nan


def _distance_to_default(value: Any, default: dict[str, Any]) -> float:
    out = 0.0
    for d in default.values():
        if isinstance(value, int | float) and isinstance(d, int | float) and not isinstance(value, bool):
            out += abs(float(value) - float(d))
        elif value != d:
            out += math.inf
    return out / max(len(default), 1)


def choose(plan: CalibrationPlan, metrics: Any, run: str) -> tuple[Calibration, dict[str, Any]]:
    """The value of each tuned method closest to the target's rate (module docstring, step 2).

    Parameters
    ----------
    plan : CalibrationPlan
        The calibration run's plan.
    metrics : RunEvaluation
        Its combined metrics.
    run : str
        Its run directory, relative to the run's (recorded).

    Returns
    -------
    calibration : Calibration
        What ``readings.json`` records: every candidate's rate and the chosen values.
    chosen : dict
        Method label -> its chosen value.

    Raises
    ------
    OmnibenchError
        When the target, or every candidate of a method, has no detection rate.
    """
    key = RATE if math.isfinite(rate_of(metrics, plan.target, RATE)) else RATE_ALL_OBJECTS
    target_rate = rate_of(metrics, plan.target, key)
    if not math.isfinite(target_rate):
        raise OmnibenchError(run, f"the target {plan.target!r} has no detection rate on the calibration clip")
    tuned, chosen = [], {}
    for m in plan.methods:
        candidates = tuple(Candidate(v, lab, rate_of(metrics, lab, key)) for v, lab in zip(m.values, m.labels,
                                                                                           strict=True))
        finite = [(i, c) for i, c in enumerate(candidates) if math.isfinite(c.rate)]
        if not finite:
            raise OmnibenchError(run, f"no candidate of {m.label!r} has a detection rate on the calibration clip")
        best = min(finite, key=lambda ic: (round(abs(ic[1].rate - target_rate) / TIE),
                                           _distance_to_default(ic[1].value, m.default), ic[0]))[1]
        chosen[m.label] = best.value
        tuned.append(TunedMethod(m.label, m.parameters, m.default, candidates, best.value))
    return Calibration(run, plan.clip, plan.target, target_rate, key, tuple(tuned)), chosen


def tuned_config(loaded: LoadedConfig, plan: CalibrationPlan, chosen: dict[str, Any], suffix: str) -> DerivedConfig:
    """The config with each tuned method at its chosen value (module docstring, step 3)."""
    raw = raw_config(loaded)
    parameters = {m.label: m for m in plan.methods}
    changes = []
    for i, det in enumerate(loaded.config.detectors):
        m = parameters.get(det.display_label)
        if m is None:
            continue
        for p in m.parameters:
            if chosen[m.label] != m.default[p]:  # a default left unwritten keeps the job identities: cached
                raw["detectors"][i]["params"][p] = chosen[m.label]
            changes.append(Change(f"detectors[{i}].params.{p}", m.default[p], chosen[m.label]))
    return DerivedConfig(sub_config(loaded, raw, suffix), tuple(changes), ())
