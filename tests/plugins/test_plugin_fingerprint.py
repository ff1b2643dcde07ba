"""Plugin components are fingerprinted by their package's sources, into their jobs' identities, and a changed
plugin is named in one line (``docs/plugins.md``)."""

from __future__ import annotations

import importlib
import sys
import textwrap

import pytest

from omnibench import registry
from omnibench.runner import fingerprint
from omnibench.runner.fingerprint import component_fingerprint
from omnibench.runner.plugins import PluginPrint, changed_plugins, plugin_prints


@pytest.fixture
def plugin_package(tmp_path, monkeypatch):
    """A package ``fp_plugin`` on ``sys.path``: a tracker class in one module, a helper in another."""
    pkg = tmp_path / "fp_plugin"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "helper.py").write_text("GAIN = 1\n")
    (pkg / "tracker.py").write_text(textwrap.dedent('''
        from fp_plugin.helper import GAIN


        class FpTracker:
            """A tracker that tracks nothing (test plugin)."""

            def __init__(self, gain: int = GAIN) -> None:
                self.gain = gain
        '''))
    monkeypatch.syspath_prepend(str(tmp_path))
    fingerprint._sources_fingerprint.cache_clear()
    module = importlib.import_module("fp_plugin.tracker")
    yield pkg, module.FpTracker
    for name in [m for m in sys.modules if m == "fp_plugin" or m.startswith("fp_plugin.")]:
        del sys.modules[name]
    fingerprint._sources_fingerprint.cache_clear()


def test_omnibench_components_are_left_to_the_code_fingerprint():
    for reg in (registry.detectors, registry.trackers, registry.metrics):
        for info in reg.infos():
            if info.cls.__module__.startswith("omnibench."):
                assert component_fingerprint(info.cls) is None, info.name


def test_a_plugin_fingerprint_changes_with_any_module_of_its_package(plugin_package):
    pkg, cls = plugin_package
    first = component_fingerprint(cls)
    assert first is not None and len(first) == 64
    assert component_fingerprint(cls) == first
    (pkg / "helper.py").write_text("GAIN = 2\n")
    fingerprint._sources_fingerprint.cache_clear()
    second = component_fingerprint(cls)
    assert second != first
    (pkg / "helper.py").write_text("GAIN = 1\n")
    fingerprint._sources_fingerprint.cache_clear()
    assert component_fingerprint(cls) == first


def test_a_plugin_adds_its_fingerprint_to_its_job_identity_only(plugin_package, monkeypatch):
    from omnibench.runner import plan

    _, cls = plugin_package
    registry.trackers.names()
    registry.trackers.add("fp_tracker", cls, origin="plugin fp_plugin.tracker:FpTracker")
    try:
        code = plan._plugin_code([("detector", "mog2"), ("tracker", "sort"), ("tracker", "fp_tracker")])
        assert code == {"tracker:fp_tracker": component_fingerprint(cls)}
        assert plan._plugin_code([("detector", "mog2"), ("tracker", "sort")]) == {}
        prints = plugin_prints(["mog2"], ["sort", "fp_tracker"])
        assert prints == [PluginPrint("tracker", "fp_tracker", "fp_plugin.tracker", code["tracker:fp_tracker"])]
    finally:
        registry.trackers._components.pop("fp_tracker", None)


def test_a_changed_plugin_is_named_in_one_line_once(tmp_path):
    store = tmp_path / "plugins"
    old = PluginPrint("detector", "mine", "my_pkg.det", "a" * 64)
    new = PluginPrint("detector", "mine", "my_pkg.det", "b" * 64)
    assert changed_plugins([old], store) == []  # first seen: nothing to compare with
    assert changed_plugins([old], store) == []  # unchanged
    assert changed_plugins([new], store) == ["plugin detector 'mine' (my_pkg.det): its code changed since the last "
                                             "run; its jobs are computed again"]
    assert changed_plugins([new], store) == []  # said once
    (next(store.iterdir())).write_text("not json")
    assert changed_plugins([old], store) == []  # an unreadable record is written again, not trusted
    assert changed_plugins([new], store) != []
