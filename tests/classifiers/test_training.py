"""The classifier's training job: only its own clips, [S2]'s class balance, cached and verified."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from omnibench.config import load_config, scored_seeds
from omnibench.runner.plan import clip_refs
from omnibench.runner.training import OTHERS_PER_VEHICLE, Labelled, balanced, cached_training, run_training

ROOT = Path(__file__).resolve().parents[2]


def test_the_training_set_takes_s2s_class_balance() -> None:
    vehicle = np.zeros(1000, dtype=bool)
    vehicle[::50] = True  # 20 vehicles, 980 others
    features = np.arange(4000, dtype=np.float32).reshape(1000, 4)
    x, y = balanced(features, vehicle, seed=0)
    assert y.sum() == 20 and (~y).sum() == round(OTHERS_PER_VEHICLE * 20) == 25
    assert np.array_equal(x[y], features[vehicle])  # every vehicle kept, in order
    x2, _ = balanced(features, vehicle, seed=0)
    assert np.array_equal(x, x2)  # seeded
    few = np.array([True, False, True])
    assert balanced(features[:3], few, seed=0)[1].tolist() == few.tolist()  # already balanced: unchanged


def _labelled(ref) -> Labelled:  # noqa: ANN001
    rng = np.random.default_rng(int(ref.synthetic["seed"]))
    vehicle = rng.random(60) < 0.3
    features = rng.normal(size=(60, 4)).astype(np.float32)
    features[:, 0] += np.where(vehicle, 3.0, -3.0)
    return Labelled(ref.clip_id, features, vehicle)


def test_training_never_sees_a_scored_clip_and_is_reused_from_the_cache(tmp_path: Path) -> None:
    loaded = load_config(ROOT / "configs" / "s2.yaml")
    scored_keys = {r.key for r in clip_refs(loaded)}
    generated: list = []
    labelled: list = []

    def generate(sub):  # noqa: ANN001, ANN202
        refs = clip_refs(sub)
        generated.extend(refs)
        return refs

    def label_all(calls):  # noqa: ANN001, ANN202
        labelled.extend(c[0] for c in calls)
        return [_labelled(c[0]) for c in calls]

    lines: list[str] = []
    trained = run_training(loaded, generate, label_all, tmp_path, lines.append)
    spec = loaded.config.classifiers[0]
    assert len(trained) == 1 and len(labelled) == len(spec.train) + len(spec.test)
    assert not {r.key for r in generated} & scored_keys
    assert not {int(r.synthetic["seed"]) for r in labelled} & scored_seeds(loaded.config)
    record = trained[0].record
    assert [c.clip_id for c in record.train] == [r.clip_id for r in labelled[:len(spec.train)]]
    assert record.train_size[0] == sum(c.vehicles for c in record.train)
    assert any("trained on" in line for line in lines)
    folder = Path(trained[0].model_path).parent
    assert cached_training(folder) == record
    labelled.clear()
    again = run_training(loaded, generate, label_all, tmp_path, lines.append)
    assert not labelled and again[0].record == record  # reused, not relabelled
    model = Path(trained[0].model_path)
    model.write_text(model.read_text().replace('"c": 1.0', '"c": 2.0'))
    assert cached_training(folder) is None  # damaged: trained again
    run_training(loaded, generate, label_all, tmp_path, lines.append)
    assert labelled and cached_training(folder) is not None
