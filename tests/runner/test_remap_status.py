"""A run records which remap its front-end timing measured, and warns when the compiled loop is unavailable."""

from __future__ import annotations

import json

import omnibench
from omnibench.camera import bilinear
from tests.runner.conftest import native_clip_config


def _small_run(tmp_path):
    cfg = native_clip_config(tmp_path, name="remap", detector="mog2", num_frames=12)
    outcome = omnibench.run(cfg, workers=1)
    assert outcome.status == "finished"
    return outcome, json.loads((outcome.run_dir / "manifest.json").read_text())


def test_the_manifest_says_compiled_and_names_numba_and_llvmlite(tmp_path, shared_cache, capsys):
    outcome, manifest = _small_run(tmp_path)
    assert manifest["extra"]["remap"] == "compiled"
    assert {"numba", "llvmlite"} <= set(manifest["packages"])
    assert "front-end remap compiled" in (outcome.run_dir / "summary.md").read_text()
    assert "compiled remap loop is unavailable" not in capsys.readouterr().out


def test_without_the_compiled_loop_a_run_warns_and_the_manifest_says_why(tmp_path, shared_cache, capsys, monkeypatch):
    monkeypatch.setattr(bilinear, "unavailable_reason", lambda: "llvmlite could not build it (test)")
    outcome, manifest = _small_run(tmp_path)
    assert manifest["extra"]["remap"] == "cv2.remap: llvmlite could not build it (test)"
    captured = capsys.readouterr()
    warnings = [line for line in (captured.out + captured.err).splitlines() if line.startswith("warning: ")]
    assert warnings == ["warning: the compiled remap loop is unavailable (llvmlite could not build it (test)); the "
                        "front end uses cv2.remap: the same detections, slower timing"]
    assert "front-end remap cv2.remap: llvmlite could not build it (test)" in (outcome.run_dir / "summary.md").read_text()
