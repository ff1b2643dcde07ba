"""Expanding a config into jobs, each with a content hash as its identity.

The data flow of a run (``docs/internals.md``, Runner): (clip generation when synthetic) -> (clip x
detector, optionally split into frame chunks, feeding every tracker attached to that
detector in the same pass) -> evaluation per (clip x detector [x tracker]) -> combined
metrics -> report.

A job's identity is a SHA-256 of everything that determines its output: the clip's
content key (for synthetic clips the scene, seed and generator version; for real clips
the fingerprints of every file the clip is read from, :mod:`~omnibench.runner.inputs`), the
component names and validated parameters, the chunk, the omnibench version and a fingerprint
of the code that computes jobs (:mod:`~omnibench.runner.fingerprint`). Equal identities mean
equal outputs, which is what makes the cache and ``--resume`` safe (``docs/guarantees.md``).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from omnibench._version import __version__
from omnibench.config import MAX_CHUNKS, LoadedConfig, chunks_problem
from omnibench.errors import OmnibenchError
from omnibench.rundir import JOB_LAYOUT_VERSION
from omnibench.runner.fingerprint import code_fingerprint, component_fingerprint


def digest(obj: Any) -> str:
    """SHA-256 (hex) of the canonical JSON of ``obj``."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class ClipRef:
    """How a worker opens a clip: a native/real annotation path, or a manifest.

    For synthetic clips ``path`` is the generated ``clip.omnibench.json`` in the cache
    (filled in once the clip exists), ``synthetic`` the generation request and ``key`` its
    digest. For real clips ``key`` is first a digest of the entry (kind, path, format); the
    runner replaces it by the digest of the clip's input fingerprints once it has opened the
    clip (:func:`omnibench.runner.inputs.check_inputs`), before planning its jobs.
    """

    clip_id: str
    key: str
    kind: str  # "synthetic" | "manifest" | "path"
    path: str
    format: str | None = None
    synthetic: dict[str, Any] | None = None
    frames: int | None = None


@dataclass(frozen=True)
class ClassifierRef:
    """A trained classifier that filters a detector's detections ([S2] Sec. III-C, ``docs/s2.md``)."""

    name: str
    params: dict[str, Any]
    model_path: str
    model_sha256: str


@dataclass(frozen=True)
class ComponentRef:
    """A configured component: registered name, validated params, label (and, for a classified detector, its
    classifier)."""

    name: str
    params: dict[str, Any]
    label: str
    classifier: ClassifierRef | None = None

    def identity(self) -> dict[str, Any]:
        """What determines the component's behaviour (the label and the model's path do not)."""
        if self.classifier is None:
            return {"name": self.name, "params": self.params}
        return {"name": self.name, "params": self.params, "classifier": {
            "name": self.classifier.name, "params": self.classifier.params, "model": self.classifier.model_sha256}}

    def create(self) -> Any:
        """The detector this entry names (wrapped with its classifier, whose model is verified first)."""
        from omnibench import registry

        detector = registry.detectors.create(self.name, self.params)
        if self.classifier is None:
            return detector
        from omnibench.classifiers.classified import ClassifiedDetector
        from omnibench.classifiers.model_file import load_model

        return ClassifiedDetector(detector, load_model(Path(self.classifier.model_path), self.classifier.model_sha256))


@dataclass(frozen=True)
class DetectJob:
    """One pass of one detector over one clip (or a chunk of it), feeding its trackers.

    ``start``/``stop`` is the recorded frame range; frames from ``warmup_start`` are fed
    to the detector and trackers first, to warm them up, and not recorded.
    """

    job_id: str
    clip: ClipRef
    detector: ComponentRef
    trackers: tuple[ComponentRef, ...]
    start: int
    stop: int
    warmup_start: int = 0
    chunk_index: int = 0
    chunks: int = 1

    @property
    def title(self) -> str:
        """Short human description."""
        chunk = f" [frames {self.start}-{self.stop}]" if self.chunks > 1 else ""
        return f"{self.clip.clip_id} x {self.detector.label}{chunk}"


@dataclass(frozen=True)
class EvalJob:
    """Evaluation of one clip x detector from its (merged) detect-job outputs."""

    job_id: str
    clip: ClipRef
    detector: ComponentRef
    trackers: tuple[ComponentRef, ...]
    detect_jobs: tuple[str, ...]

    @property
    def title(self) -> str:
        """Short human description."""
        return f"evaluate {self.clip.clip_id} x {self.detector.label}"


@dataclass
class Plan:
    """All jobs of a run."""

    clips: list[ClipRef]
    detect_jobs: list[DetectJob] = field(default_factory=list)
    eval_jobs: list[EvalJob] = field(default_factory=list)


def clip_refs(loaded: LoadedConfig) -> list[ClipRef]:
    """Resolve the config's clip entries (synthetic requests are keyed, not yet generated)."""
    from omnibench.clips.loader import manifest_id
    from omnibench.clips.synth.generate import GENERATOR_VERSION
    from omnibench.clips.synth.presets import scene_for

    refs: list[ClipRef] = []
    for i, spec in enumerate(loaded.config.clips):
        where = f"{loaded.source}: clips[{i}]"
        if spec.synthetic:
            scene_arg = str(loaded.resolve_path(spec.synthetic)) if spec.synthetic.endswith((".yaml", ".yml")) else spec.synthetic
            scene = scene_for(scene_arg)
            request = {"scene": _scene_identity(scene), "seed": spec.seed, "seconds": spec.seconds, "fps": spec.fps,
                       "size": spec.size, "generator": GENERATOR_VERSION}
            key = digest(request)
            base = Path(spec.synthetic).stem
            clip_id = spec.id or f"{base}-s{spec.seed}"
            refs.append(ClipRef(clip_id, key, "synthetic", "", None,
                                {"scene": scene_arg, "seed": spec.seed, "seconds": spec.seconds, "fps": spec.fps,
                                 "size": spec.size}, spec.frames))
        else:
            path = loaded.resolve_path(spec.manifest or spec.path or "")
            if not path.exists():
                raise OmnibenchError(where, f"file not found: {path}")
            kind = "manifest" if spec.manifest else "path"
            clip_id = spec.id or (manifest_id(path) if spec.manifest else None) or path.stem.replace(".omnibench", "")
            refs.append(ClipRef(clip_id, digest({"kind": kind, "path": str(path), "format": spec.format}), kind,
                                str(path), spec.format, None, spec.frames))
    seen: set[str] = set()
    for ref in refs:
        if ref.clip_id in seen:
            raise OmnibenchError(f"{loaded.source}: clips", f"two clips are both called {ref.clip_id!r}; give them ids")
        seen.add(ref.clip_id)
    return refs


def _scene_identity(scene: Any) -> Any:
    for attr in ("to_mapping", "model_dump", "to_dict"):
        if hasattr(scene, attr):
            return getattr(scene, attr)()
    if hasattr(scene, "__dataclass_fields__"):
        from dataclasses import asdict

        return asdict(scene)
    return repr(scene)


def build_plan(loaded: LoadedConfig, clips: list[ClipRef], frame_counts: dict[str, int],
               classified: tuple[ComponentRef, ...] = ()) -> Plan:
    """Expand the config into detect and evaluation jobs.

    Parameters
    ----------
    loaded : LoadedConfig
        The validated config.
    clips : list of ClipRef
        Resolved clips (synthetic ones already generated, so their paths are set).
    frame_counts : dict
        Number of frames per clip id (for chunking).
    classified : tuple of ComponentRef
        The classified detectors of the run's trained classifiers (:func:`classified_refs`), after its detectors.
    """
    from omnibench import registry

    cfg = loaded.config
    detectors = [ComponentRef(d.name, registry.detectors.validate(d.name, d.params), d.display_label)
                 for d in loaded.detectors] + list(classified)
    plan = Plan(clips=clips)
    code = code_fingerprint()
    for clip in clips:
        n = frame_counts[clip.clip_id]
        for det in detectors:
            trackers = tuple(
                ComponentRef(t.name, registry.trackers.validate(t.name, t.params), t.display_label)
                for t in loaded.trackers if t.detectors is None or det.label in t.detectors
            )
            chunks = _chunks(n, cfg.executor.chunk_frames, cfg.executor.chunk_warmup_frames)
            if len(chunks) > MAX_CHUNKS:
                raise OmnibenchError(f"{loaded.source}: executor.chunk_frames", chunks_problem(clip.clip_id, n,
                                                                                               len(chunks)))
            ids = []
            for ci, (start, stop, warm) in enumerate(chunks):
                ident = {"clip": clip.key, "frames": clip.frames, "detector": det.identity(),
                         "trackers": [t.identity() for t in trackers], "chunk": [start, stop, warm],
                         "version": __version__, "code": code, "format": JOB_LAYOUT_VERSION}
                plugins = _plugin_code([("detector", det.name)] + [("tracker", t.name) for t in trackers])
                if plugins:  # only plugins add the key: the identities of omnibench's own components stay as they were
                    ident["plugins"] = plugins
                job = DetectJob(digest(ident)[:20], clip, det, trackers, start, stop, warm, ci, len(chunks))
                plan.detect_jobs.append(job)
                ids.append(job.job_id)
            plan.eval_jobs.append(EvalJob(eval_job_id(ids, cfg.evaluation, det, trackers, code), clip, det, trackers,
                                          tuple(ids)))
    return plan


def classified_refs(loaded: LoadedConfig, trained: list[Any]) -> tuple[ComponentRef, ...]:
    """One detector entry per trained classifier: its detector's name and parameters, its label, its model."""
    from omnibench import registry

    detectors = {d.display_label: d for d in loaded.detectors}
    out = []
    for t in trained:
        det = detectors[t.spec.detector]
        ref = ClassifierRef(t.spec.name, registry.classifiers.validate(t.spec.name, t.spec.params), t.model_path,
                            t.record.model_sha256)
        out.append(ComponentRef(det.name, registry.detectors.validate(det.name, det.params), t.spec.label, ref))
    return tuple(out)


def eval_job_id(detect_ids: list[str] | tuple[str, ...], settings: BaseModel, detector: ComponentRef,
                trackers: tuple[ComponentRef, ...], code: str) -> str:
    """The identity of the evaluation of ``detect_ids`` under ``settings`` (the ``evaluation`` section)."""
    ident = {"detect": list(detect_ids), "evaluation": settings.model_dump(mode="json"),
             "labels": [detector.label, [t.label for t in trackers]], "version": __version__, "code": code,
             "format": JOB_LAYOUT_VERSION}
    plugins = _metric_plugin_code()
    if plugins:
        ident["plugins"] = plugins
    return digest(ident)[:20]


def _plugin_code(components: list[tuple[str, str]]) -> dict[str, str]:
    """``kind:name`` -> the fingerprint of each plugin among ``components`` (``docs/plugins.md``)."""
    from omnibench import registry

    regs = {"detector": registry.detectors, "tracker": registry.trackers}
    prints = {f"{kind}:{name}": component_fingerprint(regs[kind].get(name).cls) for kind, name in components}
    return {key: sha for key, sha in prints.items() if sha is not None}


def _metric_plugin_code() -> dict[str, str]:
    """``metric:name`` -> the fingerprint of each registered metric family from a plugin (every evaluation reads
    them all)."""
    from omnibench import registry

    prints = {f"metric:{info.name}": component_fingerprint(info.cls) for info in registry.metrics.infos()}
    return {key: sha for key, sha in prints.items() if sha is not None}


def evaluation_jobs(plan: Plan, settings: BaseModel) -> list[EvalJob]:
    """The evaluation jobs of ``plan``'s detect jobs under other evaluation ``settings``, in plan order.

    The detect jobs, hence their identities and outputs, are those of the plan; only the
    evaluation identities change with the settings, so each set of settings is its own cached job.
    """
    code = code_fingerprint()
    return [EvalJob(eval_job_id(job.detect_jobs, settings, job.detector, job.trackers, code), job.clip, job.detector,
                    job.trackers, job.detect_jobs) for job in plan.eval_jobs]


@dataclass(frozen=True)
class SharedPass:
    """Detect jobs that share one foreground model per frame: a foreground group of a :class:`ClipPass`.

    The jobs run over the same clip and frame range with detectors of one class whose
    parameters differ only in the class's ``backend_parameters``; the first job's detector
    computes the foreground, every job's detector its own back end. Each job still writes
    its own ordinary job folder (:func:`omnibench.runner.work.detect_pass`).
    """

    jobs: tuple[DetectJob, ...]

    @property
    def key(self) -> str:
        """The work unit's key: its first job's id."""
        return self.jobs[0].job_id

    @property
    def title(self) -> str:
        """Short human description."""
        more = len(self.jobs) - 1
        return self.jobs[0].title + (f" (+{more} back-end variant{'s' * (more > 1)} on its foreground)" if more else "")


def shared_passes(jobs: list[DetectJob]) -> list[SharedPass]:
    """Group detect jobs into shared passes, in plan order (a job whose detector shares nothing is alone).

    Two jobs share a pass when they have the same clip, frame range and detector class and
    their detectors' parameters, defaults filled in, are equal except for the class's declared
    ``backend_parameters`` (:attr:`omnibench.detectors.base.Detector.backend_parameters`).
    """
    groups: dict[str, list[DetectJob]] = {}
    for job in jobs:
        front = _front_identity(job.detector)
        key = digest({"clip": job.clip.key, "frames": job.clip.frames,
                      "chunk": [job.start, job.stop, job.warmup_start], "front": front if front else job.job_id})
        group = groups.setdefault(key, [])
        if all(j.job_id != job.job_id for j in group):
            group.append(job)
    return [SharedPass(tuple(group)) for group in groups.values()]


#: Most foreground groups one pass feeds: each holds a background model (a GMM at 1280 x 640 is about 80 MB), so
#: a larger set of groups of one clip is fed from several passes.
MAX_PASS_GROUPS = 12


@dataclass(frozen=True)
class ClipPass:
    """Detect jobs fed from one pass over the frames of one clip or chunk ([P] Fig. 6; ``docs/internals.md``, Runner).

    The frames are read once and handed to every foreground group; the front end runs once per
    frame and distinct front-end settings; each job keeps its identity, job folder, timing table
    and failures (:func:`omnibench.runner.work.detect_pass`).
    """

    groups: tuple[SharedPass, ...]

    @property
    def jobs(self) -> tuple[DetectJob, ...]:
        """Every job of the pass, group by group (plan order)."""
        return tuple(job for group in self.groups for job in group.jobs)

    @property
    def key(self) -> str:
        """The work unit's key: its first job's id."""
        return self.groups[0].key

    @property
    def title(self) -> str:
        """Short human description."""
        first = self.groups[0].jobs[0]
        if len(self.groups) == 1:
            return self.groups[0].title
        chunk = f" [frames {first.start}-{first.stop}]" if first.chunks > 1 else ""
        return f"{first.clip.clip_id}{chunk}: one pass for {len(self.jobs)} detectors"


def clip_passes(jobs: list[DetectJob], workers: int = 1, max_groups: int = MAX_PASS_GROUPS) -> list[ClipPass]:
    """Group detect jobs into passes over their clips, in plan order.

    Every foreground group (:func:`shared_passes`) of one clip and frame range (chunk) joins one
    pass, of at most ``max_groups`` groups. While there are fewer passes than ``workers``, the pass
    with the most groups is split in two (the first half of its groups, the rest), so every worker
    has a pass to run. Outputs do not depend on the grouping (each detector gives the tables it
    gives alone), only the work shared between them does.
    """
    if max_groups < 1:
        raise OmnibenchError("clip passes", f"a pass holds at least one foreground group (max_groups = {max_groups})")
    buckets: dict[str, list[SharedPass]] = {}
    for group in shared_passes(jobs):
        job = group.jobs[0]
        key = digest({"clip": job.clip.key, "frames": job.clip.frames, "chunk": [job.start, job.stop, job.warmup_start]})
        buckets.setdefault(key, []).append(group)
    passes: list[list[SharedPass]] = []
    for groups in buckets.values():
        passes.extend(groups[k:k + max_groups] for k in range(0, len(groups), max_groups))
    while len(passes) < workers:
        widest = max(range(len(passes)), key=lambda k: (len(passes[k]), -k), default=None)
        if widest is None or len(passes[widest]) < 2:
            break
        groups = passes[widest]
        half = (len(groups) + 1) // 2
        passes[widest:widest + 1] = [groups[:half], groups[half:]]
    return [ClipPass(tuple(groups)) for groups in passes]


def _front_identity(detector: ComponentRef) -> dict[str, Any] | None:
    """What a detector's foreground depends on: its name and every parameter that is not back-end only.

    None for a class that declares no back-end parameters (its jobs never share a pass).
    """
    from omnibench import registry

    if detector.classifier is not None:
        return None  # a classified detector never shares its foreground (its outputs are filtered)
    info = registry.detectors.get(detector.name)
    backend = getattr(info.cls, "backend_parameters", frozenset())
    if not backend:
        return None
    full = info.model(**detector.params).model_dump(mode="json")
    return {"name": detector.name, "params": {k: v for k, v in full.items() if k not in backend}}


def _chunks(n: int, chunk: int | None, warmup: int) -> list[tuple[int, int, int]]:
    """Frame ranges ``(start, stop, warmup_start)``; one whole-clip range without chunking.

    Warm-up rule: chunk ``[s, e)`` is preceded by ``min(warmup, s)`` frames that are fed
    to the detector and trackers but not recorded, so the background model has learnt
    the scene by frame ``s`` (the first chunk starts cold, exactly like the unsplit run).
    """
    if not chunk or chunk >= n:
        return [(0, n, 0)]
    return [(s, min(s + chunk, n), max(0, s - warmup)) for s in range(0, n, chunk)]
