"""Registry: registration, the entry-point path, parameter descriptions and validation."""

from __future__ import annotations

from importlib.metadata import EntryPoint

import pytest

from omnibench.errors import OmnibenchError
from omnibench.registry import Registry


@pytest.fixture()
def reg() -> Registry:
    return Registry("detector", "omnibench.detectors", None)


def test_entry_point_path_registers_a_plugin(reg):
    ep = EntryPoint(name="dummy", value="tests.foundation.dummy_plugin:DummyDetector", group="omnibench.detectors")
    info = reg.load_entry_point(ep)
    assert reg.get("dummy") is info
    assert info.summary == "A detector that detects nothing (test plugin)."
    assert [p.name for p in info.params] == ["threshold", "passes"]
    assert info.params[0].default == 0.5
    assert "in (0, 1]" in info.params[0].doc
    obj = reg.create("dummy", {"threshold": 0.25})
    assert obj.threshold == 0.25 and obj.passes == 1


def test_broken_entry_point_is_one_clear_error(reg):
    ep = EntryPoint(name="broken", value="tests.foundation.no_such_module:X", group="omnibench.detectors")
    with pytest.raises(OmnibenchError, match="entry point omnibench.detectors:broken"):
        reg.load_entry_point(ep)


def test_validation_names_the_parameter(reg):
    reg.load_entry_point(EntryPoint(name="dummy", value="tests.foundation.dummy_plugin:DummyDetector", group="g"))
    with pytest.raises(OmnibenchError) as e:
        reg.validate("dummy", {"treshold": 0.3}, where="detectors[0].params")
    assert e.value.where == "detectors[0].params.treshold" and "did you mean 'threshold'" in e.value.what
    with pytest.raises(OmnibenchError) as e:
        reg.validate("dummy", {"threshold": 2.0}, where="detectors[0].params")
    assert e.value.where == "detectors[0].params.threshold" and "less than or equal to 1" in e.value.what
    with pytest.raises(OmnibenchError) as e:
        reg.validate("dummy", {"passes": "many"}, where="p")
    assert e.value.where == "p.passes"


def test_unknown_name_suggests_close_match(reg):
    reg.add("dummy", __import__("tests.foundation.dummy_plugin", fromlist=["x"]).DummyDetector, origin="test")
    with pytest.raises(OmnibenchError, match="did you mean 'dummy'"):
        reg.get("dumy")


def test_same_name_for_another_class_is_refused(reg):
    class A:
        """A."""

    class B:
        """B."""

    reg.add("x", A, origin="a")
    reg.add("x", A, origin="a")  # idempotent for the same class
    with pytest.raises(OmnibenchError, match="already taken"):
        reg.add("x", B, origin="b")
