"""A run's methods combined elsewhere, a detector's labels at a time (``combine_methods``), give the combination
made in one process, in the jobs' label order whatever order they come back in."""

from __future__ import annotations

from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, combine_clip, combine_methods
from tests.evaluation.test_combine_progress import _jobs


def test_methods_made_elsewhere_give_the_same_combination(build, tmp_path):
    from omnibench import rundir

    settings = EvaluationSettings(bootstrap=50)
    jobs = _jobs(build, settings)
    asked: list[str] = []

    def methods_elsewhere():
        asked.append("methods")
        parts = [combine_methods([j for j in jobs if j.method_label == label], settings) for label in ("d2", "d1")]
        return {label: m for part in parts for label, m in part.items()}  # d2 first: the order is the jobs'

    def by_clip():  # each clip's labels backwards, as parts collected detector by detector may come
        return {clip: dict(reversed(combine_clip(jobs, settings, clip).items())) for clip in ("b", "a")}

    said: list[str] = []
    elsewhere = combine(jobs, settings, methods=methods_elsewhere, by_clip=by_clip, step=said.append)
    assert asked == ["methods"] and list(elsewhere.methods) == ["d1", "d2"] and said == []
    assert list(elsewhere.by_clip) == ["a", "b"] and all(list(m) == ["d1", "d2"] for m in elsewhere.by_clip.values())
    here = rundir.write_metrics(tmp_path / "here", combine(jobs, settings))
    assert rundir.write_metrics(tmp_path / "elsewhere", elsewhere).read_bytes() == here.read_bytes()


def test_evaluations_read_without_counts_keep_everything_else(build, tmp_path):
    from omnibench.evaluation.stored import read_evaluations, write_evaluations

    settings = EvaluationSettings(bootstrap=50)
    jobs = _jobs(build, settings)
    path = write_evaluations(tmp_path / "evaluations.json", jobs)
    full, bare = read_evaluations(path, match_tables=False), read_evaluations(path, match_tables=False, counts=False)
    assert [e.counts for e in bare] == [{}] * len(jobs) and all(e.counts for e in full)
    for a, b in zip(full, bare, strict=True):
        assert (a.clip_id, a.method_label, a.frames, a.notes) == (b.clip_id, b.method_label, b.frames, b.notes)
