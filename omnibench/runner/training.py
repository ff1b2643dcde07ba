"""Offline training of a run's classifiers ([S2] Sec. III-C, IV-A; ``docs/s2.md``), a cached job of its inputs.

For each ``classifiers:`` entry the runner generates the entry's ``train`` and ``test`` clips (seeds no
scored clip uses), runs the followed detector over each, and labels every detection of the frames
after the evaluation's warm-up by the ground truth it matches under the run's matching rule: matched
to a vehicle -> vehicle; matched to any other class, or unmatched -> non-vehicle; detections on
ignored objects are left out. The classifier is trained on the ``train`` clips' detections and its
accuracy measured on the ``test`` clips' (the held-out half of [S2] Sec. IV-A). The model
(:mod:`omnibench.classifiers.model_file`) and the record (:class:`TrainingRecord`) are kept in the
cache under ``classifiers/<identity>/``, the identity a digest of the clips, the detector, the
classifier, the labelling settings and the code; the record holds the model's SHA-256, which every
reader checks.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from omnibench import storage
from omnibench._version import __version__
from omnibench.errors import OmnibenchError

#: Layout version of ``training.json``.
TRAINING_FORMAT = 2
#: Non-vehicle detections per vehicle detection in the training set: [S2] Sec. IV-A's 100 images without
#: vehicles per 80 with them (RECON).
OTHERS_PER_VEHICLE = 100 / 80
MODEL_FILE = "model.json"
#: The run directory's record of its classifiers' training and test.
RUN_RECORD = "classifiers.json"
RECORD_FILE = "training.json"


@dataclass(frozen=True)
class ClipConfusion:
    """One clip's labelled detections and how the classifier called them.

    ``vehicles``/``others`` count its labelled detections; ``kept_vehicles`` the vehicles classified as
    vehicles (true positives), ``dropped_others`` the non-vehicles classified as non-vehicles (true negatives).
    """

    clip_id: str
    vehicles: int
    others: int
    kept_vehicles: int
    dropped_others: int


@dataclass(frozen=True)
class TrainingRecord:
    """What a classifier was trained on and how it did on its test clips (``classifiers.json`` of a run)."""

    label: str
    classifier: str
    params: dict[str, Any]
    detector: str
    model_sha256: str
    train: list[ClipConfusion] = field(default_factory=list)
    test: list[ClipConfusion] = field(default_factory=list)
    trained_vehicles: int = 0
    trained_others: int = 0

    @property
    def train_size(self) -> tuple[int, int]:
        """``(vehicles, non-vehicles)`` the SVM was trained on (after :func:`balanced`)."""
        return self.trained_vehicles, self.trained_others

    @property
    def labelled_size(self) -> tuple[int, int]:
        """``(vehicles, non-vehicles)`` labelled on the training clips."""
        return sum(c.vehicles for c in self.train), sum(c.others for c in self.train)

    def to_json(self) -> dict[str, Any]:
        """The record as JSON data."""
        return {"format": TRAINING_FORMAT, **asdict(self)}

    @classmethod
    def from_json(cls, data: Any, where: str) -> TrainingRecord:
        """Read a record, refusing a malformed one with ``where``."""
        try:
            if data["format"] != TRAINING_FORMAT:
                raise ValueError(f"format {data['format']!r}")
            return cls(str(data["label"]), str(data["classifier"]), dict(data["params"]), str(data["detector"]),
                       str(data["model_sha256"]), [ClipConfusion(**c) for c in data["train"]],
                       [ClipConfusion(**c) for c in data["test"]], int(data["trained_vehicles"]),
                       int(data["trained_others"]))
        except (KeyError, TypeError, ValueError) as exc:
            raise OmnibenchError(where, f"not a classifier training record: {exc}") from None


@dataclass(frozen=True)
class Labelled:
    """One clip's labelled detections: features ``(n, 4)`` and ``vehicle`` (bool per row)."""

    clip_id: str
    features: np.ndarray
    vehicle: np.ndarray


def label_clip(clip: Any, detector: Any, settings: Any) -> Labelled:
    """Run ``detector`` over ``clip`` and label its detections after the warm-up (module docstring)."""
    from omnibench.classifiers.features import features_of
    from omnibench.evaluation.api import rule_from
    from omnibench.evaluation.detection import match_detections
    from omnibench.evaluation.ground_truth import ground_truth_table, scored_frames
    from omnibench.records import JobRecorder

    rec = JobRecorder()
    feats: list[np.ndarray] = []
    meta: dict[str, Any] = {}

    def take(out: Any) -> None:
        if out is None:
            return
        meta.setdefault("size", out.image_size)
        meta.setdefault("periodic", out.periodic)
        rec.add_detections(out)
        feats.append(features_of(out.mask, out.detections, out.periodic))

    detector.reset(clip.info)
    for i, frame in enumerate(clip.open_frames()):
        take(detector.process(frame, i))
    for out in detector.flush():
        take(out)
    features = np.concatenate(feats) if feats else np.zeros((0, 4), dtype=np.float32)
    if not meta or len(features) == 0:
        return Labelled(clip.info.clip_id, features, np.zeros(0, dtype=bool))
    dets = rec.detection_table()
    dets = dets.assign(row=np.arange(len(dets)))
    frames = scored_frames(clip.info, settings.warmup_frames)
    size = tuple(meta["size"])
    gt = ground_truth_table(clip, size, frames)
    width = float(size[0]) if meta["periodic"] else None
    _, det_matches = match_detections(gt, dets, rule_from(settings), width, frames)
    cls = {(int(f), int(g)): str(c) for f, g, c in zip(gt["frame"], gt["gt"], gt["cls"], strict=True)}
    det_matches = det_matches[det_matches["status"] != "ignored"]
    vehicle = np.array([s == "tp" and cls.get((int(f), int(g))) == "vehicle" for f, g, s in
                        zip(det_matches["frame"], det_matches["gt"], det_matches["status"], strict=True)], dtype=bool)
    rows = det_matches["row"].to_numpy(np.int64)
    return Labelled(clip.info.clip_id, features[rows], vehicle)


def confusion(labelled: Labelled, model: Any) -> ClipConfusion:
    """How ``model`` classifies one clip's labelled detections."""
    called = model.is_vehicle(labelled.features) if len(labelled.features) else np.zeros(0, dtype=bool)
    v = labelled.vehicle
    return ClipConfusion(labelled.clip_id, int(v.sum()), int((~v).sum()), int((called & v).sum()),
                         int((~called & ~v).sum()))


def training_identity(spec: Any, detector_identity: dict[str, Any], clip_keys: list[str], settings: Any,
                      code: str) -> str:
    """The cache identity of one classifier's training (module docstring)."""
    from omnibench.runner.plan import digest

    return digest({"classifier": {"name": spec.name, "params": spec.params}, "detector": detector_identity,
                   "clips": clip_keys, "train": len(spec.train), "seed": settings.seed, "labels": {
                       "warmup_frames": settings.warmup_frames, "matching": settings.matching,
                       "iou_threshold": settings.iou_threshold,
                       "distance_threshold_px": settings.distance_threshold_px},
                   "version": __version__, "code": code, "format": TRAINING_FORMAT})[:20]


def cached_training(folder: Path) -> TrainingRecord | None:
    """The record of a finished training in ``folder``, or None when it is missing or damaged."""
    from omnibench.classifiers.model_file import load_model

    record_path = folder / RECORD_FILE
    if not record_path.is_file():
        return None
    try:
        record = TrainingRecord.from_json(storage.read_json(record_path), str(record_path))
        load_model(folder / MODEL_FILE, record.model_sha256)
    except OmnibenchError:
        return None
    return record


def label_job(ref: Any, detector: str, params: dict[str, Any], settings: Any) -> Labelled:
    """One clip's labelled detections (a job of the run's executor): open ``ref``, run the detector, label."""
    from omnibench import registry
    from omnibench.runner.work import open_ref

    return label_clip(open_ref(ref), registry.detectors.create(detector, params), settings)


def balanced(features: np.ndarray, vehicle: np.ndarray, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The training set with [S2] Sec. IV-A's class balance: at most :data:`OTHERS_PER_VEHICLE` non-vehicles per
    vehicle (a seeded sample of them, in their order), every vehicle (RECON)."""
    others = np.flatnonzero(~vehicle)
    keep = max(1, int(round(OTHERS_PER_VEHICLE * int(vehicle.sum()))))
    if len(others) <= keep:
        return features, vehicle
    rng = np.random.default_rng([seed, 0x5325])
    rows = np.sort(np.concatenate([np.flatnonzero(vehicle), rng.choice(others, keep, replace=False)]))
    return features[rows], vehicle[rows]


def train_classifier(spec: Any, train_sets: list[Labelled], test_sets: list[Labelled], folder: Path,
                     seed: int = 0) -> TrainingRecord:
    """Train ``spec`` on the ``train_sets``' detections (:func:`balanced`), test it on every detection of the
    ``test_sets``, store both in ``folder``."""
    from omnibench import registry
    from omnibench.classifiers.model_file import save_model

    features, vehicle = balanced(np.concatenate([s.features for s in train_sets]),
                                 np.concatenate([s.vehicle for s in train_sets]), seed)
    model = registry.classifiers.create(spec.name, spec.params).fit(features, vehicle)
    folder.mkdir(parents=True, exist_ok=True)
    sha = save_model(folder / MODEL_FILE, model)
    record = TrainingRecord(spec.label, spec.name, dict(spec.params), spec.detector, sha,
                            [confusion(s, model) for s in train_sets], [confusion(s, model) for s in test_sets],
                            int(vehicle.sum()), int((~vehicle).sum()))
    storage.write_json(folder / RECORD_FILE, record.to_json())
    return record


@dataclass(frozen=True)
class Trained:
    """A trained classifier of the run: its entry, its record and where its model is."""

    spec: Any
    record: TrainingRecord
    model_path: str


def run_training(loaded: Any, generate: Any, label_all: Any, cache: Path, log: Any) -> list[Trained]:
    """Train (or reuse from the cache) every classifier of ``loaded``.

    ``generate(sub_loaded)`` generates the synthetic clips of a config and returns their refs (the
    run's own generation stage); ``label_all(calls)`` runs :func:`label_job` on each argument tuple
    of ``calls`` (on the run's executor) and returns the results in order; ``log`` prints one line.
    """
    from omnibench import registry
    from omnibench.runner.fingerprint import code_fingerprint

    cfg = loaded.config
    out: list[Trained] = []
    detectors = {d.display_label: d for d in cfg.detectors}
    for spec in cfg.classifiers or []:
        detector = detectors[spec.detector]
        clips = [*spec.train, *spec.test]
        sub = loaded.model_copy(update={"config": cfg.model_copy(update={"clips": clips})})
        refs = generate(sub)
        params = registry.detectors.validate(detector.name, detector.params)
        ident = training_identity(spec, {"name": detector.name, "params": params}, [r.key for r in refs],
                                  cfg.evaluation, code_fingerprint())
        folder = cache / "classifiers" / ident
        record = cached_training(folder)
        if record is None or record.label != spec.label:
            log(f"training classifier {spec.label} on {len(spec.train)} clips, testing on {len(spec.test)}")
            sets = label_all([(r, detector.name, params, cfg.evaluation) for r in refs])
            record = train_classifier(spec, sets[:len(spec.train)], sets[len(spec.train):], folder,
                                      cfg.evaluation.seed)
        vehicles, others = record.train_size
        labelled = record.labelled_size
        log(f"classifier {spec.label}: trained on {vehicles} vehicle and {others} non-vehicle detections (of "
            f"{labelled[0]} and {labelled[1]} labelled)")
        out.append(Trained(spec, record, str(folder / MODEL_FILE)))
    return out


def save_training(run_dir: Path, records: list[TrainingRecord]) -> None:
    """Write the run's :data:`RUN_RECORD` (the training set's size and class balance, the test confusions)."""
    storage.write_json(Path(run_dir) / RUN_RECORD, {"classifiers": [r.to_json() for r in records]})


def load_training(run_dir: Path) -> list[TrainingRecord]:
    """The run's classifier records (empty when it trained none)."""
    path = Path(run_dir) / RUN_RECORD
    if not path.is_file():
        return []
    data = storage.read_json(path)
    try:
        return [TrainingRecord.from_json(r, str(path)) for r in data["classifiers"]]
    except (KeyError, TypeError) as exc:
        raise OmnibenchError(str(path), f"not a classifier record: {exc}") from None
