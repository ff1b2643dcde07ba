"""Every built-in component registers the same way, is found without an import list, and says what it is."""

from __future__ import annotations

import importlib
import inspect

import pytest

from omnibench import registry
from omnibench.detectors.base import Detector
from omnibench.evaluation.family import MetricFamily
from omnibench.registry import builtin_modules
from omnibench.trackers.base import Tracker

KINDS = [(registry.detectors, "omnibench.detectors", Detector), (registry.trackers, "omnibench.trackers", Tracker),
         (registry.metrics, "omnibench.evaluation.families", MetricFamily)]


def defined_components(package: str, base: type) -> list[type]:
    """The concrete subclasses of ``base`` defined (not imported) in the modules of ``package``."""
    found = []
    for name in builtin_modules(package):
        module = importlib.import_module(name)
        for _, obj in inspect.getmembers(module, inspect.isclass):
            if obj.__module__ == name and issubclass(obj, base) and not inspect.isabstract(obj):
                found.append(obj)
    return found


@pytest.mark.parametrize(("reg", "package", "base"), KINDS, ids=[k[1] for k in KINDS])
def test_every_component_a_builtin_module_defines_is_registered(reg, package, base):
    registered = {info.cls for info in reg.infos()}
    missing = [f"{c.__module__}.{c.__qualname__}" for c in defined_components(package, base) if c not in registered]
    assert not missing, f"defined but not registered (add @registry.{reg.kind}s.register): {missing}"
    assert registered <= set(defined_components(package, base))  # nothing registered from elsewhere


def test_a_forgotten_registration_is_caught(monkeypatch):
    class Unregistered(MetricFamily):  # defined in a family module but never registered
        section = "unregistered"

        def compute(self, job):
            return None

        def combine(self, jobs):
            return None

    module = importlib.import_module("omnibench.evaluation.families.timing")
    Unregistered.__module__ = module.__name__
    monkeypatch.setattr(module, "Unregistered", Unregistered, raising=False)
    assert Unregistered in defined_components("omnibench.evaluation.families", MetricFamily)
    assert Unregistered not in {info.cls for info in registry.metrics.infos()}


@pytest.mark.parametrize("reg", [registry.detectors, registry.trackers], ids=["detectors", "trackers"])
def test_every_builtin_method_says_what_it_is(reg):
    kinds = {info.name: info.cls.method_kind for info in reg.infos()}
    assert set(kinds.values()) <= {"paper", "reconstruction", "baseline"}, kinds


def test_method_kinds_of_the_paper_methods():
    kind = {i.name: i.cls.method_kind for i in [*registry.detectors.infos(), *registry.trackers.infos()]}
    assert kind["proposed"] == kind["paper_kalman"] == "paper"
    assert {kind[n] for n in ("con1", "con2", "con3", "s1_block_motion", "s2_egomotion_mog", "s3_horn_schunck")} == {
        "reconstruction"}
    assert {kind[n] for n in ("mog2", "knn", "frame_difference", "sort")} == {"baseline"}


def test_registries_find_their_modules_without_an_import_list():
    modules = builtin_modules("omnibench.evaluation.families")
    assert modules[0] == "omnibench.evaluation.families"
    assert {"omnibench.evaluation.families.tracking", "omnibench.evaluation.families.timing"} <= set(modules)
