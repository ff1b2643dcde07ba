"""``storage.json_text`` writes the text ``json.dumps(indent=2, sort_keys=True)`` gives of the plain values, to the
byte, for every kind of value a run writes (and leaves values it does not know to ``json.dumps``)."""

from __future__ import annotations

import json
import math
from collections import OrderedDict, namedtuple
from enum import IntEnum
from pathlib import Path

import numpy as np
import pytest

from omnibench import storage


def _reference(obj) -> str:
    return json.dumps(storage._jsonable(obj), indent=2, sort_keys=True, allow_nan=False)


class Level(IntEnum):
    LOW = 1


Pair = namedtuple("Pair", "a b")


def _random_value(gen: np.random.Generator, depth: int):
    pick = int(gen.integers(0, 14 if depth < 4 else 9))
    if pick == 0:
        return float(gen.normal() * 10 ** int(gen.integers(-8, 12)))
    if pick == 1:
        return [math.nan, math.inf, -math.inf, -0.0, 0.0, 1e-320, 5e300][int(gen.integers(0, 7))]
    if pick == 2:
        return int(gen.integers(-10 ** 12, 10 ** 12)) * int(gen.choice([1, 10 ** 9]))
    if pick == 3:
        return ["", "plain", "é ünïcode", 'quote " and \\ slash', "tab\tline\n", "\u2603 snow", "\x00\x1f"][
            int(gen.integers(0, 7))]
    if pick == 4:
        return [True, False, None][int(gen.integers(0, 3))]
    if pick == 5:
        return [np.float64(gen.normal()), np.int64(gen.integers(0, 99)), np.bool_(True), np.float32(0.1),
                np.str_("np text"), np.float64("nan")][int(gen.integers(0, 6))]
    if pick == 6:
        return Path("/tmp/x y/é")
    if pick == 7:
        return Level.LOW
    if pick == 8:
        return [[], {}, ()][int(gen.integers(0, 3))]
    if pick in (9, 10):
        keys = ["b", "a", "B", "10", "9", "é", 3, True, None, 2.5, np.str_("n")]
        return {keys[int(k)]: _random_value(gen, depth + 1) for k in gen.integers(0, len(keys), int(gen.integers(0, 6)))}
    if pick == 11:
        return OrderedDict((f"k{k}", _random_value(gen, depth + 1)) for k in range(int(gen.integers(0, 4))))
    if pick == 12:
        return Pair(_random_value(gen, depth + 1), _random_value(gen, depth + 1))
    return [_random_value(gen, depth + 1) for _ in range(int(gen.integers(0, 5)))]


@pytest.mark.parametrize("seed", range(40))
def test_json_text_is_the_indented_sorted_json_dumps(seed):
    value = {"root": _random_value(np.random.default_rng(seed), 0), "more": [_random_value(np.random.default_rng(seed + 99), 0)]}
    assert storage.json_text(value) == _reference(value)


def test_scalars_and_empty_containers():
    for value in (1.5, -0.0, 10 ** 30, "x", None, True, [], {}, (), [[]], {"a": {}}, math.nan, np.float64(2.0)):
        assert storage.json_text(value) == _reference(value), value


def test_values_json_cannot_write_raise_its_error():
    with pytest.raises(TypeError) as ours:
        storage.json_text({"a": [1, object()]})
    with pytest.raises(TypeError) as theirs:
        _reference({"a": [1, object()]})
    assert str(ours.value).split(" is not")[0] == str(theirs.value).split(" is not")[0]


def test_write_json_writes_the_text(tmp_path):
    value = {"b": [1, 2.5, math.nan], "a": {"z": None, "y": "é"}}
    path = storage.write_json(tmp_path / "x.json", value)
    assert path.read_text(encoding="utf-8") == _reference(value) + "\n"
