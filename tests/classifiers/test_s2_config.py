"""The classifier's clips are never scored: configs/s2.yaml's seeds are disjoint, an overlap is refused."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from omnibench.config import config_hash, load_config, scored_seeds, training_seeds
from omnibench.errors import OmnibenchError

ROOT = Path(__file__).resolve().parents[2]


def test_the_s2_config_trains_and_tests_on_seeds_no_scored_clip_uses() -> None:
    loaded = load_config(ROOT / "configs" / "s2.yaml")
    cfg = loaded.config
    assert cfg.classifiers
    scored = scored_seeds(cfg)
    assert scored and all(c.synthetic for c in cfg.clips)
    for spec in cfg.classifiers:
        learnt = training_seeds(spec)
        assert learnt and not learnt & scored
        assert not {c.seed for c in spec.train} & {c.seed for c in spec.test}
    assert set(cfg.s2.still) | set(cfg.s2.moving) == {c.id for c in cfg.clips}


def _broken(tmp_path: Path, change) -> str:  # noqa: ANN001
    data = yaml.safe_load((ROOT / "configs" / "s2.yaml").read_text())
    change(data)
    path = tmp_path / "s2.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(OmnibenchError) as info:
        load_config(path)
    return str(info.value)


def test_a_training_seed_of_a_scored_clip_is_refused_naming_the_key(tmp_path: Path) -> None:
    def scored_seed(data: dict) -> None:
        data["classifiers"][0]["train"][1]["seed"] = data["clips"][0]["seed"]

    assert "classifiers[0].train[1].seed" in _broken(tmp_path, scored_seed)

    def shared(data: dict) -> None:
        data["classifiers"][0]["test"][0]["seed"] = data["classifiers"][0]["train"][0]["seed"]

    assert "classifiers[0].test" in _broken(tmp_path, shared)

    def unknown(data: dict) -> None:
        data["classifiers"][0]["detector"] = "nope"

    assert "classifiers[0].detector" in _broken(tmp_path, unknown)

    def bad_param(data: dict) -> None:
        data["classifiers"][0]["params"] = {"c": -1}

    assert "classifiers[0].params.c" in _broken(tmp_path, bad_param)

    def bad_cell(data: dict) -> None:
        data["s2"]["moving"] = ["moving-9"]

    assert "s2.moving[0]" in _broken(tmp_path, bad_cell)


def test_a_config_without_classifiers_hashes_as_before() -> None:
    loaded = load_config(ROOT / "configs" / "quick.yaml")
    dumped = loaded.config.model_dump(mode="json")
    assert dumped["classifiers"] is None and dumped["s2"] is None
    assert config_hash(loaded.config) == loaded.hash
    import hashlib
    import json

    for key in ("sweep", "robustness", "classifiers", "s2"):
        dumped.pop(key)
    assert hashlib.sha256(json.dumps(dumped, sort_keys=True, separators=(",", ":")).encode()).hexdigest() == loaded.hash
