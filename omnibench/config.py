"""The typed run configuration, loaded from YAML.

A config names the clips to run on, the detectors and trackers to run, how to
evaluate and report, where to run (executor) and where to write (output). It is read
with :func:`omnibench.storage.read_yaml`, ``${VAR}`` / ``${VAR:-default}`` are replaced from the
environment (:mod:`omnibench.containment.variables`; :meth:`LoadedConfig.record` keeps them as written, so a run
records a variable by name, never its value), and pydantic v2 models validate it: unknown keys are rejected with their
full key path, component parameters are validated against the component's own
signature (:mod:`omnibench.registry`), and referenced files must exist. Every problem
becomes one :class:`~omnibench.errors.OmnibenchError` naming the file or key.

A ``sweep:`` section (``docs/sweeps.md``; :mod:`omnibench.sweeps.expand`) is expanded here: the
run's entries (:attr:`LoadedConfig.detectors`, :attr:`LoadedConfig.trackers`) are the
config's with each swept entry replaced by one ordinary entry per point, and
:attr:`LoadedConfig.points` lists the points. A config without a sweep runs its own entries.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import re
from pathlib import Path
from typing import Annotated, Any, Literal

import pydantic
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, field_validator, model_validator

from omnibench import storage
from omnibench.clips.limits import MAX_CLIP_FRAMES, MAX_CLIP_ID, MAX_SEED, MAX_WORKERS, clip_id_problem
from omnibench.containment.variables import Reference, expand_tree, settled, unchanged, written_tree
from omnibench.errors import OmnibenchError, model_keys, unknown_key
from omnibench.evaluation.params import NUMBER, StrictBool
from omnibench.evaluation.settings import EvaluationSettings
from omnibench.paper.roles import MethodRoles
from omnibench.sweeps.expand import MAX_POINTS, SweepEntry, expand_entry
from omnibench.sweeps.points import SweepPoint

_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False)

#: Bounds of a clip entry: longer, faster or larger clips are refused by ``validate`` before anything renders.
MAX_SECONDS = 3600.0
MAX_FPS = 240.0
MIN_SIDE, MAX_SIDE = 16, 8192
MAX_FRAMES = MAX_CLIP_FRAMES
#: Longest component label, characters; its file-name form (``storage.safe_label``) is also at most
#: :data:`MAX_LABEL_BYTES` bytes of UTF-8, so that the run's per-tracker files can be named after it.
MAX_LABEL = 120
MAX_LABEL_BYTES = 200
#: Longest config ``name`` (the run directory is named ``<name>-<UTC time>-<hash>``).
MAX_NAME = 120
#: Most candidate values of one tuned method (each is a calibration run).
MAX_TUNE_VALUES = 64
#: Most chunks one clip is split into (``executor.chunk_frames``): each chunk is a job of every detector.
MAX_CHUNKS = 10_000


def chunks_problem(clip_id: str, frames: int, chunks: int) -> str:
    """The message of a clip split into more than :data:`MAX_CHUNKS` chunks."""
    return (f"clip {clip_id} of {frames} frames splits into {chunks} chunks, more than the {MAX_CHUNKS} a clip may "
            "have; give a larger chunk_frames")


def check_size(text: str) -> tuple[int, int]:
    """``(w, h)`` of a ``WxH`` frame size, each side within ``MIN_SIDE..MAX_SIDE``; else ValueError."""
    match = re.fullmatch(r"(\d+)x(\d+)", text)
    if not match:
        raise ValueError(f"size must be WxH (for example 1280x640), got {text!r}")
    w, h = int(match.group(1)), int(match.group(2))
    if not (MIN_SIDE <= w <= MAX_SIDE and MIN_SIDE <= h <= MAX_SIDE):
        raise ValueError(f"size {text} is outside {MIN_SIDE}..{MAX_SIDE} pixels per side")
    return w, h


def label_problem(label: str) -> str | None:
    """What is wrong with a detector or tracker label (None when it is fine; see :data:`MAX_LABEL`)."""
    if len(label) > MAX_LABEL:
        return f"a label has at most {MAX_LABEL} characters (got {len(label)})"
    if len(storage.safe_label(label).encode("utf-8")) > MAX_LABEL_BYTES:
        return f"a label's file name is at most {MAX_LABEL_BYTES} bytes of UTF-8; shorten {label!r}"
    if any(not c.isprintable() for c in label):
        return f"label {label!r} holds a control character"
    return None


def _checked(problem: Any) -> Any:
    """A pydantic after-validator raising ``problem(value)``, when there is one, as a ValueError."""
    def check(value: Any) -> Any:
        if value is not None:
            what = problem(value)
            if what:
                raise ValueError(what)
        return value
    return AfterValidator(check)


#: A component label and a clip id, checked where they are declared.
Label = Annotated[str, Field(max_length=MAX_LABEL), _checked(label_problem)]
ClipId = Annotated[str, Field(min_length=1, max_length=MAX_CLIP_ID), _checked(clip_id_problem)]


class ClipSpec(BaseModel):
    """One clip entry: exactly one of ``synthetic``, ``manifest`` or ``path``.

    ``synthetic`` names a preset (``sunny``, ``cloudy`` ...) or a scene YAML file;
    ``manifest`` a clip manifest YAML (see ``annotations/``); ``path`` a video, image
    folder or dataset folder read with ``format`` (auto-detected when omitted).
    """

    model_config = _STRICT
    id: ClipId | None = None
    synthetic: str | None = None
    manifest: str | None = None
    path: str | None = None
    format: str | None = None
    seed: Annotated[int, Field(ge=0, le=MAX_SEED), NUMBER] = 0
    seconds: Annotated[float, Field(gt=0, le=MAX_SECONDS), NUMBER] | None = None
    fps: Annotated[float, Field(gt=0, le=MAX_FPS), NUMBER] | None = None
    size: str | None = None
    frames: Annotated[int, Field(gt=0, le=MAX_FRAMES), NUMBER] | None = None

    @field_validator("size")
    @classmethod
    def _size(cls, v: str | None) -> str | None:
        if v is not None:
            check_size(v)
        return v

    @model_validator(mode="after")
    def _exactly_one_source(self) -> ClipSpec:
        given = [k for k in ("synthetic", "manifest", "path") if getattr(self, k)]
        if len(given) != 1:
            raise ValueError("a clip needs exactly one of 'synthetic', 'manifest' or 'path'"
                             + (f" (got {', '.join(given)})" if given else ""))
        return self


class ComponentSpec(BaseModel):
    """A detector or tracker entry: registered ``name``, its ``params``, an optional ``label``."""

    model_config = _STRICT
    name: str
    params: dict[str, Any] = Field(default_factory=dict)
    label: Label | None = None

    @property
    def display_label(self) -> str:
        """The label used in tables and reports (defaults to the name)."""
        return self.label or self.name


class TrackerSpec(ComponentSpec):
    """A tracker entry; ``detectors`` lists the detector labels it runs on (default: all)."""

    detectors: list[str] | None = None


class ClassifierSpec(BaseModel):
    """A classifier entry ([S2] Sec. III-C, ``docs/s2.md``): it filters one detector's detections.

    Parameters
    ----------
    name : str
        Registered classifier (``omnibench.registry.classifiers``: ``s2_svm``).
    label : str
        The classified detector's label: trackers name it in their ``detectors`` as they name a detector.
    detector : str
        Label of the detector whose detections it classifies.
    params : dict
        The classifier's parameters.
    train, test : list of ClipSpec
        Synthetic clips it is trained on and its accuracy is measured on; never scored clips (their
        seeds differ from every scored clip's).
    """

    model_config = _STRICT
    name: str
    label: Label
    detector: str
    params: dict[str, Any] = Field(default_factory=dict)
    train: list[ClipSpec] = Field(min_length=1, max_length=64)
    test: list[ClipSpec] = Field(min_length=1, max_length=64)


class S2Cells(BaseModel):
    """Which clips and methods are the four cells of [S2]'s track-success tables ([S2] Sec. IV-B, ``docs/s2.md``).

    Parameters
    ----------
    still, moving : list of str
        Clip ids of the still and of the moving camera.
    without_classifier, with_classifier : str
        Method labels (``<detector>+<tracker>``) tracking without and with the classifier.
    """

    model_config = _STRICT
    still: list[str] = Field(min_length=1, max_length=64)
    moving: list[str] = Field(min_length=1, max_length=64)
    without_classifier: str
    with_classifier: str


class ReportSettings(BaseModel):
    """Which report files a run writes."""

    model_config = _STRICT
    formats: list[Literal["html", "md"]] = Field(default_factory=lambda: ["html", "md"])
    title: str | None = None


class ExecutorSettings(BaseModel):
    """Where jobs run: ``local`` process pool or a ``dask`` cluster.

    Parameters
    ----------
    kind : {"local", "dask"}
        Executor.
    workers : int or None
        Worker processes (default: the number of cores).
    address : str or None
        ``tcp://HOST:PORT`` of a running dask scheduler; None starts a LocalCluster.
    chunk_frames : int or None
        Split long clips into chunks of this many frames (None = whole clips).
    chunk_warmup_frames : int
        Frames replayed before each chunk to warm the background model up.
    """

    model_config = _STRICT
    kind: Literal["local", "dask"] = "local"
    workers: Annotated[int, Field(ge=1, le=MAX_WORKERS), NUMBER] | None = None
    address: str | None = None
    chunk_frames: Annotated[int, Field(ge=1, le=MAX_FRAMES), NUMBER] | None = None
    chunk_warmup_frames: Annotated[int, Field(ge=0, le=MAX_FRAMES), NUMBER] = 100


class TuneEntry(BaseModel):
    """The tuned threshold of one comparison method: its parameters and their candidate values.

    Parameters
    ----------
    parameters : list of str
        Parameter names of the method's detector, all set to each candidate value together (Con1-R's
        and Con2-R's frame and background thresholds are one threshold of two masks; a single name
        may be given as a string).
    values : list
        Candidate values, each validated against the detector's parameter types.
    """

    model_config = _STRICT
    parameters: list[str] = Field(min_length=1)
    values: list[Any] = Field(min_length=1, max_length=MAX_TUNE_VALUES)

    @field_validator("parameters", mode="before")
    @classmethod
    def _one_name(cls, v: Any) -> Any:
        return [v] if isinstance(v, str) else v


class TuneSettings(BaseModel):
    """How the ``tuned_thresholds`` reading tunes the comparison methods (``omnibench.runner.tuning``).

    Parameters
    ----------
    target : str
        Label of the detector whose detection rate the others are tuned to ([P]'s proposed method).
    methods : dict
        Detector label -> its :class:`TuneEntry`.
    """

    model_config = _STRICT
    target: str = "proposed"
    methods: dict[str, TuneEntry] = Field(min_length=1)


class RobustnessSettings(BaseModel):
    """Which reasonable readings of [P] a run makes (``omnibench.paper.readings``, ``docs/robustness.md``).

    Parameters
    ----------
    rescore : bool
        Re-score the run's detections under every re-scoring reading (default true).
    readings : list of str
        Ids of the re-run readings to make, each a run of its own inside the run directory.
    calibration : ClipSpec or None
        The clip the ``tuned_thresholds`` reading tunes on; never one of the scored clips (its seed
        differs from every scored synthetic clip's).
    tune : TuneSettings or None
        The target and the tuned parameters of ``tuned_thresholds``.
    """

    model_config = _STRICT
    rescore: StrictBool = True
    readings: list[str] = Field(default_factory=list)
    calibration: ClipSpec | None = None
    tune: TuneSettings | None = None


class OutputSettings(BaseModel):
    """Where run directories go."""

    model_config = _STRICT
    runs_dir: str = "runs"


class Config(BaseModel):
    """A whole run configuration (see ``configs/`` for examples)."""

    model_config = _STRICT
    name: str | None = Field(default=None, pattern=r"^[A-Za-z0-9_.\-]+$", max_length=MAX_NAME)
    description: str = ""
    clips: list[ClipSpec] = Field(min_length=1)
    detectors: list[ComponentSpec] = Field(min_length=1)
    trackers: list[TrackerSpec] = Field(default_factory=list)
    evaluation: EvaluationSettings = Field(default_factory=EvaluationSettings)
    report: ReportSettings = Field(default_factory=ReportSettings)
    executor: ExecutorSettings = Field(default_factory=ExecutorSettings)
    output: OutputSettings = Field(default_factory=OutputSettings)
    #: Detector or tracker label -> its sweep (:mod:`omnibench.sweeps.expand`).
    sweep: dict[str, SweepEntry] | None = None
    #: Which labels play the methods of [P]'s claims (``docs/robustness.md``).
    paper_roles: MethodRoles = Field(default_factory=MethodRoles)
    #: The readings the run makes (None: every re-scoring reading, no re-run reading).
    robustness: RobustnessSettings | None = None
    #: Classifiers between a detector and its trackers ([S2] Sec. III-C, ``docs/s2.md``).
    classifiers: list[ClassifierSpec] | None = None
    #: The cells of [S2]'s track-success tables; a run with it decides [S2]'s claims (``docs/s2.md``).
    s2: S2Cells | None = None

    @property
    def robustness_settings(self) -> RobustnessSettings:
        """The ``robustness`` section, its defaults when the config has none."""
        return self.robustness or RobustnessSettings()


class LoadedConfig(BaseModel):
    """A validated config with where it came from, its hash and the entries the run runs.

    ``detectors`` and ``trackers`` are the config's own entries, or, with a ``sweep:``
    section, its entries with every swept one replaced by its points; ``points`` are those
    points (empty without a sweep).
    """

    model_config = ConfigDict(arbitrary_types_allowed=True)
    config: Config
    source: str
    base_dir: str
    name: str
    hash: str
    detectors: list[ComponentSpec] = Field(default_factory=list)
    trackers: list[TrackerSpec] = Field(default_factory=list)
    points: list[SweepPoint] = Field(default_factory=list)
    #: The values taken from the environment (``${VAR}``), with their text as written.
    references: tuple[Reference, ...] = ()

    def record(self) -> dict[str, Any]:
        """The config as a run records it (``manifest.json``, the report): the validated config's JSON form with
        every value taken from the environment put back as its ``${VAR}`` text."""
        return written_tree(self.config.model_dump(mode="json"), self.references)

    def written_at(self, *key: str | int) -> str | None:
        """The text as written of the value at ``key`` (``"clips", 0, "path"``) when it came from the environment."""
        return next((r.text for r in self.references if r.key == key), None)

    def resolve_path(self, value: str) -> Path:
        """A path from the config, relative paths taken from the config file's folder."""
        p = Path(value).expanduser()
        return p if p.is_absolute() else (Path(self.base_dir) / p)


def json_schema() -> dict[str, Any]:
    """The JSON Schema of :class:`Config`."""
    return Config.model_json_schema()


def load_config(path: str | Path, overrides: dict[str, Any] | None = None) -> LoadedConfig:
    """Read, interpolate and validate a config file.

    Parameters
    ----------
    path : str or Path
        YAML file.
    overrides : dict, optional
        Top-level keys replacing those of the file (``omnibench.run(..., executor=...)``).

    Raises
    ------
    OmnibenchError
        For a missing file, YAML syntax error (with line), unknown key, wrong type,
        unknown component or parameter, value out of range, unset variable, missing
        referenced file or duplicate label.
    """
    path = Path(path)
    raw = storage.read_yaml(path, "config file")
    if not isinstance(raw, dict):
        raise OmnibenchError(str(path), "a config must be a mapping of sections (clips, detectors, ...)")
    raw, refs = interpolate(raw, str(path))
    if overrides:
        raw = {**raw, **overrides}
        refs = tuple(r for r in refs if r.key[0] not in overrides)
    return with_references(validate_mapping(raw, source=str(path), base_dir=str(path.parent)), refs)


def interpolate(raw: dict[str, Any], source: str) -> tuple[dict[str, Any], tuple[Reference, ...]]:
    """``raw`` with every ``${VAR}`` / ``${VAR:-default}`` replaced from the environment, and where they were.

    Raises
    ------
    OmnibenchError
        ``<source>: <key>`` for a variable that is unset and has no default.
    """
    def missing(key: str, name: str) -> str:
        raise OmnibenchError(f"{source}: {key}", f"environment variable {name} is not set")

    return expand_tree(raw, missing)


def with_references(loaded: LoadedConfig, refs: tuple[Reference, ...]) -> LoadedConfig:
    """``loaded`` knowing which of its values came from the environment (``refs`` of :func:`interpolate`)."""
    if not refs:
        return loaded
    return loaded.model_copy(update={"references": settled(loaded.config.model_dump(mode="json"), refs)})


def validate_mapping(raw: dict[str, Any], source: str, base_dir: str,
                     references: tuple[Reference, ...] = ()) -> LoadedConfig:
    """Validate an already-parsed config mapping (see :func:`load_config`).

    ``references`` are those of a config ``raw`` is derived from (:attr:`LoadedConfig.references`); the ones whose
    value ``raw`` still holds are kept, so a derived config records them by name too.
    """
    try:
        cfg = Config.model_validate(raw)
    except pydantic.ValidationError as exc:
        raise validation_error(exc, source) from None
    loaded = LoadedConfig(config=cfg, source=source, base_dir=base_dir, name=cfg.name or Path(source).stem,
                          hash=config_hash(cfg), detectors=list(cfg.detectors), trackers=list(cfg.trackers),
                          references=unchanged(cfg.model_dump(mode="json"), references) if references else ())
    _check_semantics(loaded)
    if cfg.sweep:
        loaded = _expand_sweep(loaded)
    return loaded


def config_hash(cfg: Config) -> str:
    """SHA-256 of the resolved config (canonical JSON), hex; a config without a sweep or a robustness section hashes
    as it did before those sections existed."""
    dumped = cfg.model_dump(mode="json")
    for optional in ("sweep", "robustness", "classifiers", "s2"):  # a config without them hashes as it did before they existed
        if dumped.get(optional) is None:
            dumped.pop(optional, None)
    text = json.dumps(dumped, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _expand_sweep(loaded: LoadedConfig) -> LoadedConfig:
    """The run's entries with every swept entry replaced by its points (module docstring; ``docs/sweeps.md``)."""
    from omnibench import registry

    cfg, src = loaded.config, loaded.source
    sweep = cfg.sweep or {}
    detector_labels = [d.display_label for d in cfg.detectors]
    tracker_labels = [t.display_label for t in cfg.trackers]
    total = sum(e.size() for e in sweep.values())
    if total > MAX_POINTS:
        raise OmnibenchError(f"{src}: sweep", f"{total} points are more than the {MAX_POINTS} one config may sweep; "
                             "sweep fewer values or sample the space")
    points: dict[str, list[SweepPoint]] = {}
    for label, entry in sweep.items():
        where = f"{src}: sweep.{label}"
        if label in detector_labels and label in tracker_labels:
            raise OmnibenchError(where, f"both a detector and a tracker are labelled {label!r}; give them labels")
        if label in detector_labels:
            spec: ComponentSpec = cfg.detectors[detector_labels.index(label)]
            reg = registry.detectors
        elif label in tracker_labels:
            if entry.trackers:
                raise OmnibenchError(f"{where}.trackers", "only a detector's sweep can take its trackers along")
            spec = cfg.trackers[tracker_labels.index(label)]
            reg = registry.trackers
        else:
            close = difflib.get_close_matches(label, detector_labels + tracker_labels, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else \
                f" (labels: {', '.join(detector_labels + tracker_labels)})"
            raise OmnibenchError(where, f"no detector or tracker is labelled {label!r}{hint}")
        points[label] = expand_entry(entry, label, spec.name, spec.params, reg, where)

    def replaced(entries: list, labels: list[str]) -> list:
        out = []
        for spec, label in zip(entries, labels, strict=True):
            if label not in points or sweep[label].include_base:
                out.append(spec)
            out.extend(spec.model_copy(update={"params": {**spec.params, **p.params}, "label": p.label})
                       for p in points.get(label, []))
        return out

    detectors = replaced(cfg.detectors, detector_labels)
    trackers = [_retarget(t, detector_labels, sweep, points) for t in replaced(cfg.trackers, tracker_labels)]
    for section, entries in (("detectors", detectors), ("trackers", trackers)):
        seen: dict[str, str] = {}
        for e in entries:
            name = storage.safe_label(e.display_label)
            problem = label_problem(e.display_label)
            if problem:
                raise OmnibenchError(f"{src}: sweep", f"a point of the {section}: {problem} (sweep fewer parameters "
                                     "at once, or give the swept entry a shorter label)")
            if name in seen:
                raise OmnibenchError(f"{src}: sweep", f"the {section} {seen[name]!r} and {e.display_label!r} have the "
                                     f"same file name {name!r}; label them apart")
            seen[name] = e.display_label
    every = [p for label in detector_labels + tracker_labels if label in points for p in points[label]]  # entry order
    return loaded.model_copy(update={"detectors": detectors, "trackers": trackers, "points": every})


def _retarget(tracker: TrackerSpec, detector_labels: list[str], sweep: dict[str, SweepEntry],
              points: dict[str, list[SweepPoint]]) -> TrackerSpec:
    """A tracker's detectors after a sweep: a swept detector's points when its sweep takes trackers along."""
    if not any(label in points for label in detector_labels):
        return tracker
    targets: list[str] = []
    for label in tracker.detectors if tracker.detectors is not None else detector_labels:
        if label not in points:
            targets.append(label)
            continue
        if sweep[label].include_base:
            targets.append(label)
        if sweep[label].trackers:
            targets.extend(p.label for p in points[label])
    return tracker.model_copy(update={"detectors": targets})


def _check_semantics(loaded: LoadedConfig) -> None:
    from omnibench import registry

    cfg, src = loaded.config, loaded.source
    for i, clip in enumerate(cfg.clips):
        _check_clip(clip, loaded, f"{src}: clips[{i}]")
    _unique([c.id for c in cfg.clips if c.id], src, "clips", "id")
    for section, reg in (("detectors", registry.detectors), ("trackers", registry.trackers)):
        entries = getattr(cfg, section)
        for i, comp in enumerate(entries):
            reg.get(comp.name, where=f"{src}: {section}[{i}].name")
            reg.validate(comp.name, comp.params, where=f"{src}: {section}[{i}].params")
        _unique([c.display_label for c in entries], src, section, "label")
    labels = {d.display_label for d in cfg.detectors} | {c.label for c in cfg.classifiers or []}
    for i, tr in enumerate(cfg.trackers):
        for j, name in enumerate(tr.detectors or []):
            if name not in labels:
                raise OmnibenchError(f"{src}: trackers[{i}].detectors[{j}]", f"no detector labelled {name!r}")
    if cfg.robustness is not None:
        _check_robustness(cfg.robustness, loaded)
    if cfg.classifiers or cfg.s2 is not None:
        _check_classifiers(loaded)


def _check_clip(clip: ClipSpec, loaded: LoadedConfig, where: str) -> None:
    """A clip entry's referenced file exists, its synthetic scene is a preset or a scene file that parses."""
    for key in ("manifest", "path"):
        value = getattr(clip, key)
        if value and not loaded.resolve_path(value).exists():
            raise OmnibenchError(f"{where}.{key}", f"file not found: {loaded.resolve_path(value)}")
    if clip.synthetic:
        _check_scene(clip, loaded, where)


def _check_scene(clip: ClipSpec, loaded: LoadedConfig, where: str) -> None:
    """A synthetic clip names a preset or a scene YAML file that exists and parses, and the clip's ``seconds``,
    ``fps`` and ``size`` make a scene the generator renders (the checks of the run's generation, here)."""
    from omnibench.clips.synth.presets import PRESETS, scene_for
    from omnibench.clips.synth.spec import resolve_scene

    value = clip.synthetic or ""
    if value.endswith((".yaml", ".yml")):
        path = loaded.resolve_path(value)
        if not path.exists():
            raise OmnibenchError(f"{where}.synthetic", f"scene file not found: {path}")
        try:
            scene = scene_for(str(path))
        except OmnibenchError as exc:
            raise OmnibenchError(f"{where}.synthetic", f"{exc.where}: {exc.what}") from None
    elif value not in PRESETS:
        close = difflib.get_close_matches(value, list(PRESETS), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else f" (presets: {', '.join(PRESETS)})"
        raise OmnibenchError(f"{where}.synthetic", f"unknown scene preset {value!r}{hint}")
    else:
        scene = scene_for(value)
    try:
        spec = resolve_scene(scene, clip.seconds, clip.fps, None if clip.size is None else check_size(clip.size))
    except OmnibenchError as exc:
        inner = exc.where.split(": ", 1)[-1]  # the scene's key: seconds, fps, frame_size.0, rig.image_size ...
        key = inner if inner in ("seconds", "fps") else "size" if clip.size is not None and "size" in inner \
            else "synthetic"
        raise OmnibenchError(f"{where}.{key}", exc.what if inner == key else f"{inner}: {exc.what}") from None
    chunk = loaded.config.executor.chunk_frames
    frames = max(1, int(round(spec.seconds * spec.fps)))
    frames = min(frames, clip.frames) if clip.frames else frames
    if chunk and -(-frames // chunk) > MAX_CHUNKS:
        raise OmnibenchError(f"{loaded.source}: executor.chunk_frames",
                             chunks_problem(clip.id or f"{Path(value).stem}-s{clip.seed}", frames, -(-frames // chunk)))


def _check_robustness(rob: RobustnessSettings, loaded: LoadedConfig) -> None:
    """The ``robustness`` section: known re-run reading ids, a calibration clip never scored, a valid tune section."""
    from omnibench import registry
    from omnibench.paper.readings import READINGS, rerun_readings

    cfg, where = loaded.config, f"{loaded.source}: robustness"
    rerun = [r.id for r in rerun_readings()]
    seen: set[str] = set()
    for i, rid in enumerate(rob.readings):
        key = f"{where}.readings[{i}]"
        if rid not in rerun:
            if rid in {r.id for r in READINGS}:
                raise OmnibenchError(key, f"{rid!r} is a re-scoring reading, which every run makes (readings lists "
                                          f"re-run readings: {', '.join(rerun)})")
            close = difflib.get_close_matches(rid, rerun, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else f" (re-run readings: {', '.join(rerun)})"
            raise OmnibenchError(key, f"unknown re-run reading {rid!r}{hint}")
        if rid in seen:
            raise OmnibenchError(key, f"reading {rid!r} is listed twice")
        seen.add(rid)
    if rob.calibration is not None:
        _check_clip(rob.calibration, loaded, f"{where}.calibration")
        scored = {c.seed for c in cfg.clips if c.synthetic}
        if rob.calibration.synthetic and rob.calibration.seed in scored:
            raise OmnibenchError(f"{where}.calibration.seed", f"seed {rob.calibration.seed} is also a scored clip's "
                                 "seed; the calibration clip must never be scored (choose another seed)")
    if "tuned_thresholds" in rob.readings:
        for key in ("calibration", "tune"):
            if getattr(rob, key) is None:
                raise OmnibenchError(f"{where}.{key}", f"the tuned_thresholds reading needs a {key} section")
    if rob.tune is None:
        return
    detectors = {d.display_label: d for d in cfg.detectors}

    def known(label: str, key: str) -> ComponentSpec:
        if label not in detectors:
            close = difflib.get_close_matches(label, list(detectors), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else f" (detectors: {', '.join(detectors)})"
            raise OmnibenchError(key, f"no detector labelled {label!r}{hint}")
        return detectors[label]

    known(rob.tune.target, f"{where}.tune.target")
    for label, entry in rob.tune.methods.items():
        key = f"{where}.tune.methods.{label}"
        spec = known(label, key)
        if label == rob.tune.target:
            raise OmnibenchError(key, f"{label!r} is the target; it cannot be tuned to itself")
        for j, value in enumerate(entry.values):
            if value in entry.values[:j]:
                raise OmnibenchError(f"{key}.values[{j}]", f"value {value!r} is listed twice")
            registry.detectors.validate(spec.name, {**spec.params, **{p: value for p in entry.parameters}},
                                        where=f"{key}.values[{j}]")


def scored_seeds(cfg: Config) -> set[int]:
    """The seeds of every scored synthetic clip."""
    return {c.seed for c in cfg.clips if c.synthetic}


def training_seeds(spec: ClassifierSpec) -> set[int]:
    """The seeds of every clip a classifier is trained or tested on."""
    return {c.seed for c in (*spec.train, *spec.test)}


def _check_classifiers(loaded: LoadedConfig) -> None:
    """Classifier entries: known names and parameters, a detector to follow, synthetic clips never scored."""
    from omnibench import registry

    cfg, src = loaded.config, loaded.source
    detectors = [d.display_label for d in cfg.detectors]
    scored_seed_values = scored_seeds(cfg)
    for i, spec in enumerate(cfg.classifiers or []):
        where = f"{src}: classifiers[{i}]"
        registry.classifiers.validate(spec.name, spec.params, where=f"{where}.params")
        if spec.detector not in detectors:
            raise OmnibenchError(f"{where}.detector", f"no detector labelled {spec.detector!r}")
        if spec.label in detectors:
            raise OmnibenchError(f"{where}.label", f"a detector is labelled {spec.label!r} already")
        for part in ("train", "test"):
            for j, clip in enumerate(getattr(spec, part)):
                if not clip.synthetic:
                    raise OmnibenchError(f"{where}.{part}[{j}]", "classifiers learn from synthetic clips only")
                _check_clip(clip, loaded, f"{where}.{part}[{j}]")
                if clip.seed in scored_seed_values:
                    raise OmnibenchError(f"{where}.{part}[{j}].seed",
                                         f"seed {clip.seed} is a scored clip's seed: training and testing use "
                                         "seeds no scored clip uses")
        train = {c.seed for c in spec.train}
        both = sorted(train & {c.seed for c in spec.test})
        if both:
            raise OmnibenchError(f"{where}.test", f"seed {both[0]} is a training seed as well")
    _unique([c.label for c in cfg.classifiers or []], src, "classifiers", "label")
    if cfg.s2 is not None:
        ids = {c.id for c in cfg.clips if c.id}
        for part in ("still", "moving"):
            for j, clip_id in enumerate(getattr(cfg.s2, part)):
                if clip_id not in ids:
                    raise OmnibenchError(f"{src}: s2.{part}[{j}]", f"no clip has the id {clip_id!r}")


def _unique(values: list[str], src: str, section: str, key: str) -> None:
    seen: set[str] = set()
    for i, v in enumerate(values):
        if v in seen:
            raise OmnibenchError(f"{src}: {section}[{i}].{key}", f"duplicate {key} {v!r} (give each entry its own label)")
        seen.add(v)


def validation_error(exc: pydantic.ValidationError, source: str, model: type[BaseModel] | None = None) -> OmnibenchError:
    """The first problem of a pydantic validation as one ``<source>: <key>: <what>`` error.

    An unknown key of ``model`` (default :class:`Config`) says which key was meant, or which keys the place has.
    """
    err = exc.errors()[0]
    key = _key_path(err["loc"])
    msg = err["msg"].removeprefix("Value error, ")
    if err["type"] == "extra_forbidden":
        msg = unknown_key(err["loc"][-1], model_keys(Config if model is None else model, err["loc"]))
    elif err["type"] == "missing":
        msg = "required key is missing"
    elif "input" in err and err["type"] not in ("too_short", "too_long", "value_error"):
        shown = repr(err["input"])
        msg = f"{msg} (got {shown if len(shown) <= 80 else shown[:77] + '...'})"
    return OmnibenchError(f"{source}: {key}" if key else source, msg)


def _key_path(loc: tuple) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out
