"""The code fingerprint in job identities: job code changes it, reports and the command line do not."""

from __future__ import annotations

from pathlib import Path

from omnibench.runner.fingerprint import PACKAGE_ROOT, code_fingerprint


def _tree(root: Path) -> Path:
    for rel in ("detectors/proposed.py", "evaluation/clear.py", "reporting/report.py", "gate/check.py",
                "clips/synth/render.py", "clips/model.py", "cli/run.py", "cli/root.py", "sweeps/pareto.py",
                "runner/summary.py"):
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(f"# {rel}\n")
    return root


def test_job_code_changes_the_fingerprint_and_other_code_does_not(tmp_path):
    root = _tree(tmp_path / "a")
    first = code_fingerprint(root)
    for rel in ("reporting/report.py", "gate/check.py", "clips/synth/render.py", "cli/run.py", "cli/root.py",
                "sweeps/pareto.py", "runner/summary.py"):
        (root / rel).write_text("# edited\n")
        assert code_fingerprint(root) == first, rel
    for k, rel in enumerate(("detectors/proposed.py", "evaluation/clear.py", "clips/model.py")):
        other = _tree(tmp_path / f"b{k}")
        (other / rel).write_text("# a changed algorithm\n")
        assert code_fingerprint(other) != first, rel


def test_same_tree_same_fingerprint_and_the_package_has_one(tmp_path):
    assert code_fingerprint(_tree(tmp_path / "x")) == code_fingerprint(_tree(tmp_path / "y"))
    assert len(code_fingerprint()) == 64 and (PACKAGE_ROOT / "detectors").is_dir()
