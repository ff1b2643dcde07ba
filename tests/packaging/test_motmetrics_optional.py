"""``motmetrics`` is a test dependency only: the base install does not declare it, and a
run's manifest records package versions without it."""

from __future__ import annotations

import tomllib
from importlib.metadata import PackageNotFoundError
from pathlib import Path

from omnibench import manifest

REPO = Path(__file__).resolve().parents[2]


def test_motmetrics_is_not_a_base_dependency():
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    assert not any(d.startswith("motmetrics") for d in project["dependencies"])
    assert any(d.startswith("motmetrics") for d in project["optional-dependencies"]["dev"])


def test_package_versions_without_motmetrics(monkeypatch):
    real = manifest.version

    def version(name: str) -> str:
        if name == "motmetrics":
            raise PackageNotFoundError(name)
        return real(name)

    monkeypatch.setattr(manifest, "version", version)
    found = manifest.package_versions()
    assert "motmetrics" not in found and found["numpy"]
