"""Running a config end to end: generate, detect, evaluate, combine (the report is the caller's next step).

The run directory ``runs/<config-name>-<UTC time>-<config hash 8>/`` (layout:
:mod:`omnibench.rundir`) receives the manifest first, then one folder per finished job
under ``jobs/`` (each renamed into place whole), then ``metrics.json``; the CLI and the
API write the report after :func:`execute`. Finished jobs are also kept in a
content-addressed cache (``$OMNIBENCH_CACHE``, default ``~/.cache/omnibench``), so
re-running the same config, or ``--resume RUN_DIR`` after a crash or Ctrl-C, skips every
job that already finished; ``--force`` recomputes.

A job that fails (corrupt clip, detector error) is reported with its clip and component;
the others finish and the run ends with status ``failed`` (exit 1).
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from contextlib import ExitStack, suppress
from dataclasses import replace
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from omnibench import rundir
from omnibench.camera import bilinear
from omnibench.config import LoadedConfig
from omnibench.errors import OmnibenchError, StorageError
from omnibench.evaluation.settings import EvaluationSettings
from omnibench.evaluation.short_clips import short_clip_notes
from omnibench.manifest import Manifest, utc_now
from omnibench.rundir.records import ClipEntry, DetectEntry, EvalJobEntry
from omnibench.runner import work
from omnibench.runner.claims import decide_claims, with_made_readings
from omnibench.runner.eta import evaluate_work, pass_work, render_work
from omnibench.runner.executors import interrupts_held, make_executor
from omnibench.runner.folders import RunFolder, open_cache
from omnibench.runner.inputs import keyed_ref
from omnibench.runner.outcome import Failure, RunOutcome, describe
from omnibench.runner.phases import PhaseClock
from omnibench.runner.plan import ClipPass, ClipRef, EvalJob, Plan, build_plan, classified_refs, clip_passes, clip_refs
from omnibench.runner.plugins import changed_plugins, plugin_prints
from omnibench.runner.progress import RunProgress
from omnibench.runner.readings import CombineRequest, ReadingStages, make_readings, rescoring_evaluations
from omnibench.runner.s2 import write_s2
from omnibench.runner.training import label_job, run_training, save_training
from omnibench.sweeps.points import load_points, save_points
from omnibench.sweeps.results import write_sweep_results

__all__ = ["Failure", "RunOutcome", "cache_root", "describe", "execute", "finish", "new_run_dir"]


def cache_root() -> Path:
    """The cache directory (``$OMNIBENCH_CACHE`` or ``~/.cache/omnibench``)."""
    env = os.environ.get("OMNIBENCH_CACHE")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "omnibench"


def new_run_dir(loaded: LoadedConfig) -> Path:
    """A fresh run directory name under the config's runs directory."""
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    base = Path(loaded.config.output.runs_dir)
    run_dir = base / f"{loaded.name}-{stamp}-{loaded.hash[:8]}"
    k = 1
    while run_dir.exists():
        k += 1
        run_dir = base / f"{loaded.name}-{stamp}-{loaded.hash[:8]}-{k}"
    return run_dir


#: What a run does last with its executor still open: ``(outcome, the executor's local worker pool or None)``
#: (:func:`omnibench.api.report` writes the report there, drawing its figures on the run's warm workers).
Then = Callable[[RunOutcome, ProcessPoolExecutor | None], object]


def execute(loaded: LoadedConfig, *, run_dir: Path | None = None, workers: int | None = None, executor: str | None = None,
            address: str | None = None, force: bool = False, quiet: bool = False, plain: bool = False,
            then: Then | None = None) -> RunOutcome:
    """Run ``loaded`` and return the outcome (see the module docstring).

    ``then``, when given, is called with the outcome and the executor's local worker pool
    (:meth:`~omnibench.runner.executors.Executor.local_pool`) after the run's own progress display has closed and
    before the workers stop: the report is written there, on processes that have already imported omnibench.
    """
    exec_cfg = loaded.config.executor
    kind = executor or exec_cfg.kind
    n_workers = workers or exec_cfg.workers
    open_cache(cache_root())
    run_dir = Path(run_dir) if run_dir is not None else new_run_dir(loaded)
    folder = RunFolder.make(run_dir)
    progress = RunProgress(quiet=quiet, force_plain=plain)
    manifest = pool = None
    try:
        manifest = _open_manifest(loaded, run_dir)
        pool = make_executor(kind, n_workers, address or exec_cfg.address)
        _warm_workers(pool)
        with progress:
            outcome = _execute_in(loaded, run_dir, manifest, pool, progress, force)
    except KeyboardInterrupt:  # resumable: the run directory stays, marked interrupted (unless it has no manifest)
        if pool is not None:
            pool.close(cancel=True)
        if manifest is None:
            folder.discard()
        _stop(manifest, run_dir, "interrupted")
        raise
    except BaseException:  # before its first job the run leaves nothing; after it, a failed run to resume
        if pool is not None:
            pool.close(cancel=True)
        if not folder.discard():
            _stop(manifest, run_dir, "failed")
        raise
    try:
        if then is not None:
            then(outcome, pool.local_pool())
    except BaseException:
        pool.close(cancel=True)
        raise
    pool.close()
    return outcome


def _warm_workers(pool) -> None:
    """Start the executor's local workers now, each importing what evaluating and combining need (``work.warm``):
    a run whose jobs all come from the cache would otherwise wait for them at its combination, the first use of its
    workers. Nothing waits for these calls (they are not the executor's jobs)."""
    local = pool.local_pool()
    if local is None:
        return
    with interrupts_held():  # the pool starts a worker process on a submit
        for _ in range(pool.workers):
            local.submit(work.warm)


def _open_manifest(loaded: LoadedConfig, run_dir: Path) -> Manifest:
    """The run directory's manifest, new or resumed, saved with status ``running``."""
    resumed = rundir.is_run(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    manifest = Manifest.load(run_dir) if resumed else Manifest.new(loaded.record(), loaded.hash, loaded.source)
    manifest.extra.update(config_dir=str(Path(loaded.base_dir).resolve()))
    manifest.status, manifest.finished_utc = "running", None
    manifest.save(run_dir)
    return manifest


def _stop(manifest: Manifest | None, run_dir: Path, status: str) -> None:
    """Record how a run ended by an exception; a refusal of the system now must not hide that exception."""
    if manifest is None:
        return
    manifest.status, manifest.finished_utc = status, utc_now()
    with suppress(OmnibenchError, OSError):
        manifest.save(run_dir)


def _execute_in(loaded: LoadedConfig, run_dir: Path, manifest: Manifest, pool, progress: RunProgress,
                force: bool) -> RunOutcome:
    """Every stage of a run on an executor that is already running (the run's own, or its parent's for a reading)."""
    cache = cache_root()
    outcome = RunOutcome(run_dir, "running")
    clock = PhaseClock(outcome.phases, lambda: pool.worker_cpu_seconds)
    manifest.extra.update(executor=pool.name, workers=pool.workers)
    progress.log(f"run directory: {run_dir}")
    manifest.extra.update(remap=_remap_path(progress))
    _plan_estimate(loaded, progress)
    with clock.phase("generate"):
        for stale in work.clean_stale_temp(cache / "clips") + work.clean_stale_temp(cache / "jobs"):
            progress.log(f"removed the temporary folder of a killed job: {stale}")
        clips = _generate(loaded, pool, progress, cache / "clips", outcome)
    trained = []
    if loaded.config.classifiers:
        with clock.phase("train"):  # the classifiers' training clips, their labelled detections and the models
            trained = run_training(loaded, lambda sub: _generate(sub, pool, progress, cache / "clips", outcome),
                                   lambda calls: _label_all(pool, progress, calls), cache, progress.log)
            if trained:
                save_training(run_dir, [t.record for t in trained])
    with clock.phase("open clips"):  # and plan the jobs
        recorded = _recorded_paths(loaded, clips)
        clips, counts, changed = _open_clips(clips, outcome, progress, cache / "inputs")
        plan = build_plan(loaded, clips, counts, classified_refs(loaded, trained))
        progress.estimate.know_detect_jobs((j.job_id, j.stop - j.start) for j in plan.detect_jobs)
        for line in changed_plugins(plugin_prints([d.name for d in loaded.detectors],
                                                  [t.name for t in loaded.trackers]), cache / "plugins"):
            progress.log(line)
        _warn_short_clips(loaded, plan, counts, progress)
        if loaded.points:
            save_points(run_dir, loaded.points)
            progress.log(f"sweep: {len(loaded.points)} points, {len(plan.detect_jobs)} detect and "
                         f"{len(plan.eval_jobs)} evaluation jobs")
    with clock.phase("detect"):
        failed_detect = _detect(plan, pool, progress, cache / "jobs", run_dir, force, outcome, changed)
        if outcome.computed:  # the load the detectors ran under (the real-time claim reports it)
            manifest.extra.update(load_average=round(os.getloadavg()[0], 2), cpus=os.cpu_count())
            manifest.save(run_dir)
    with clock.phase("evaluate"):
        _evaluate(loaded.config.evaluation, plan.eval_jobs, pool, progress, cache / "jobs", run_dir, force, outcome,
                  failed_detect)
    with ExitStack() as writing:
        with clock.phase("combine"):
            outcome.metrics, written = _combine(loaded, plan, run_dir, outcome, recorded, progress, pool)
            writing.enter_context(written)  # metrics.json and jobs.json, while the readings start on the workers
            if loaded.config.s2 is not None and outcome.metrics is not None and not outcome.failures:
                written.wait()  # [S2]'s cells are read from the run directory
                for claim in write_s2(run_dir, loaded.config):
                    progress.log(f"[S2] claim {claim.id}: {claim.verdict}")
            if loaded.points or load_points(run_dir):  # a sweep's points may be in the run directory alone
                progress.step("combining", "writing the sweep table")
                written.wait()  # the sweep table is read from metrics.json
            write_sweep_results(run_dir)  # sweep.parquet / sweep.csv, only when the run has sweep points
        stages = ReadingStages(
            evaluate=lambda settings, jobs, title, into: _evaluate(settings, jobs, pool, progress, cache / "jobs",
                                                                    run_dir, force, into, failed_detect, title,
                                                                    "readings"),
            combine=lambda requests: _combine_readings(requests, pool, progress, run_dir),
            run=lambda sub, sub_dir: _sub_run(sub, sub_dir, pool, progress, force),
            log=progress.log, warn=progress.warn)
        with clock.phase("readings"):
            record = make_readings(loaded, plan, run_dir, outcome, stages)
            if record is not None and outcome.metrics is not None:
                outcome.metrics = with_made_readings(outcome.metrics, record, run_dir, loaded.config.paper_roles,
                                                     _load_of(run_dir))
                written.wait()  # the first metrics.json is in place before it is replaced
                rundir.write_metrics(run_dir, outcome.metrics)
            written.wait()  # in place before the run records its end
    finish(manifest, run_dir, outcome, final=not loaded.config.report.formats)
    return outcome


def _plan_estimate(loaded: LoadedConfig, progress: RunProgress) -> None:
    """The whole run's frame work as the config gives it, before any clip is opened (:mod:`omnibench.runner.eta`):
    synthetic clips' frames to render, one pass over them for every detector, an evaluation per detector, and as
    many again for each re-scoring reading. Each stage replaces its part with its exact work when it starts."""
    frames = [work.generated_frames(ref) for ref in clip_refs(loaded) if ref.kind == "synthetic"]
    detectors = len(loaded.detectors)
    progress.estimate.plan("generate", sum(render_work(f) for f in frames))
    progress.estimate.plan("detect", sum(pass_work(f, detectors) for f in frames))
    evaluations = sum(evaluate_work(f) * detectors for f in frames)
    progress.estimate.plan("evaluate", evaluations)
    progress.estimate.plan("readings", evaluations, stages=rescoring_evaluations(loaded))


def _sub_run(loaded: LoadedConfig, run_dir: Path, pool, progress: RunProgress, force: bool) -> RunOutcome:
    """A run of its own inside the run directory (a re-run reading), on the parent's executor and cache.

    Its manifest says ``failed`` or ``interrupted`` when it ends by an exception; jobs it left in
    the executor are collected first, so the parent's next stage starts with an empty executor.
    """
    manifest = _open_manifest(loaded, run_dir)
    try:
        return _execute_in(loaded, run_dir, manifest, pool, progress, force)
    except KeyboardInterrupt:
        _stop(manifest, run_dir, "interrupted")
        raise
    except BaseException:
        _stop(manifest, run_dir, "failed")
        for _ in pool.results():  # jobs a failed stage left running
            pass
        raise


def finish(manifest: Manifest, run_dir: Path, outcome: RunOutcome, final: bool = True) -> None:
    """Record the run's end in its manifest.

    With ``final`` false (a report is still to be written) the status is ``reporting``: a run is
    ``finished`` or ``failed`` only once every output exists (the report writer calls this again). The phases
    measured so far (``outcome.phases``) replace those of an earlier invocation of the run.
    """
    outcome.status = "failed" if outcome.failures else "finished"
    manifest.status = outcome.status if final else "reporting"
    manifest.finished_utc = utc_now()
    manifest.extra.update(jobs_reused=outcome.reused, jobs_computed=outcome.computed,
                          failures=[f.to_json() for f in outcome.failures],
                          phases=[p.to_json() for p in outcome.phases])
    manifest.save(run_dir)


def _generate(loaded: LoadedConfig, pool, progress: RunProgress, clips_cache: Path, outcome: RunOutcome) -> list[ClipRef]:
    refs = clip_refs(loaded)
    todo = [r for r in refs if r.kind == "synthetic" and not _reuse_clip(r, clips_cache, progress)]
    progress.stage("generating synthetic clips", len(todo))
    frames = {r.clip_id: work.generated_frames(r) for r in todo}  # each scene resolved once
    progress.estimate.begin("generate", sum(render_work(n) for n in frames.values()))
    queue = pool.progress_queue()
    for ref in todo:
        progress.job_started(ref.clip_id, f"generate {ref.clip_id}", frames[ref.clip_id], render_work(frames[ref.clip_id]))
        pool.submit(ref.clip_id, work.generate, ref, str(clips_cache), queue)
    for key, done, error in pool.results(lambda: _drain(queue, progress)):
        _raise_storage(error)
        if error is not None:
            progress.job_finished(key, False, describe(error))
            raise error if isinstance(error, OmnibenchError) else OmnibenchError(f"clip {key}", describe(error))
        progress.job_finished(key, True, seconds=done.seconds)
        outcome.computed += 1
    return [replace(r, path=str(clips_cache / r.key / "clip.omnibench.json")) if r.kind == "synthetic" else r for r in refs]


def _label_all(pool, progress: RunProgress, calls: list[tuple]) -> list:
    """The labelled detections of each training or test clip of a classifier, labelled on the executor."""
    progress.stage("labelling the classifier's clips", len(calls))
    for k, args in enumerate(calls):
        progress.job_started(f"label-{k}", f"label {args[0].clip_id}", 0)
        pool.submit(f"label-{k}", label_job, *args)
    out = {}
    for key, done, error in pool.results():
        _raise_storage(error)
        if error is not None:
            progress.job_finished(key, False, describe(error))
            raise error if isinstance(error, OmnibenchError) else OmnibenchError("classifier training", describe(error))
        progress.job_finished(key, True)
        out[key] = done
    return [out[f"label-{k}"] for k in range(len(calls))]


def _open_clips(clips: list[ClipRef], outcome: RunOutcome, progress: RunProgress,
                inputs_store: Path) -> tuple[list[ClipRef], dict[str, int], dict[str, str]]:
    """Open every clip once for its frame count (printing its reader's warnings) and fingerprint the input files of
    each real clip into its key (:mod:`omnibench.runner.inputs`); a clip that cannot be read fails its jobs, not the
    run. Also returns, by clip id, which inputs changed since the last run of the clip."""
    usable, counts, changed = [], {}, {}
    for ref in clips:
        try:
            found = work.survey(ref)
            for line in found.warnings:
                progress.warn(line)
            ref, change = keyed_ref(ref, found.inputs, inputs_store)
            if change is not None:
                changed[ref.clip_id] = change
        except (OmnibenchError, OSError) as exc:  # an unreadable file is the clip's failure, not the run's
            outcome.failures.append(Failure(f"clip {ref.clip_id}", ref.clip_id, "clip reader", describe(exc)))
            progress.log(f"clip {ref.clip_id} skipped: {describe(exc)}")
            continue
        counts[ref.clip_id] = found.frames
        usable.append(ref)
    return usable, counts, changed


def _remap_path(progress: RunProgress) -> str:
    """``compiled`` when the front end's compiled remap loop builds here, else a warning and the reason.

    Detections are the same either way (``omnibench/camera/bilinear.py``); the timing tables are not, so the
    manifest records which remap this machine's timing measured.
    """
    reason = bilinear.unavailable_reason()
    if reason is None:
        return "compiled"
    progress.warn(f"the compiled remap loop is unavailable ({reason}); the front end uses cv2.remap: the same "
                  "detections, slower timing")
    return f"cv2.remap: {reason}"


def _warn_short_clips(loaded: LoadedConfig, plan: Plan, counts: dict[str, int], progress: RunProgress) -> None:
    """One ``warning:`` line for each warm-up or detector initialisation a clip is too short for (``docs/metrics.md``)."""
    settings = loaded.config.evaluation
    seen = set()
    for job in plan.eval_jobs:
        clip = job.clip.clip_id
        lines = short_clip_notes(clip, counts[clip], detector=job.detector.name, detector_label=job.detector.label,
                                 detector_params=job.detector.params, warmup_frames=settings.warmup_frames,
                                 timing_warmup_frames=settings.timing_warmup_frames)
        for line in lines:
            if line not in seen:
                seen.add(line)
                progress.warn(line)


def _detect(plan: Plan, pool, progress: RunProgress, jobs_cache: Path, run_dir: Path, force: bool,
            outcome: RunOutcome, changed: dict[str, str]) -> set[str]:
    """Run the detect jobs not reused; ``changed`` says, by clip id, which inputs changed since the clip's last
    run (one line per clip whose jobs are then computed)."""
    todo = []
    for job in plan.detect_jobs:
        if not force and _reuse(job.job_id, jobs_cache, run_dir, progress):
            outcome.reused += 1
        else:
            todo.append(job)
    for clip_id in dict.fromkeys(job.clip.clip_id for job in todo):
        if clip_id in changed:
            progress.log(f"clip {clip_id}: {changed[clip_id]} since the cached run; recomputing")
    passes = clip_passes(todo, pool.workers)  # only the jobs still to compute share passes
    unit = f"passes over the clips for {len(todo)} jobs" if len(passes) < len(todo) else "jobs"
    progress.stage("detecting and tracking", len(passes), unit)
    frames_of = {u.key: u.jobs[0].stop - u.jobs[0].warmup_start for u in passes}
    progress.estimate.begin("detect", sum(pass_work(frames_of[u.key], len(u.jobs)) for u in passes))
    queue = pool.progress_queue()
    by_key = {unit.key: unit for unit in passes}
    for unit in passes:
        for job in unit.jobs:
            if force:
                shutil.rmtree(jobs_cache / job.job_id, ignore_errors=True)
                shutil.rmtree(rundir.job_dir(run_dir, job.job_id), ignore_errors=True)
        progress.job_started(unit.key, unit.title, frames_of[unit.key], pass_work(frames_of[unit.key], len(unit.jobs)))
        pool.submit(unit.key, work.detect_pass, unit, [str(jobs_cache / j.job_id) for j in unit.jobs], queue)
    failed: set[str] = set()
    for key, done, error in pool.results(lambda: _drain(queue, progress)):
        _raise_storage(error)
        unit = by_key[key]
        results = [work.JobFailed(job.job_id, "detect", describe(error)) for job in unit.jobs] if error is not None \
            else done
        for job, result in zip(unit.jobs, results, strict=True):
            if isinstance(result, work.JobFailed):
                failed.add(job.job_id)
                outcome.failures.append(Failure(job.job_id, job.clip.clip_id, f"detector {job.detector.label}",
                                                result.error))
                continue
            rundir.place_job(jobs_cache / job.job_id, rundir.job_dir(run_dir, job.job_id))
            outcome.computed += 1
        progress.job_finished(key, not any(isinstance(r, work.JobFailed) for r in results), _pass_note(unit, results),
                              seconds=next((r.seconds for r in results if isinstance(r, work.JobDone)), None))
    return failed


def _pass_note(unit: ClipPass, results: list[work.JobDone | work.JobFailed]) -> str:
    """What failed in a pass, one line: the error when every job failed with it, else each failed detector's."""
    errors = [(job.detector.label, r.error) for job, r in zip(unit.jobs, results, strict=True)
              if isinstance(r, work.JobFailed)]
    if not errors:
        return ""
    if len(errors) == len(results) and len({e for _, e in errors}) == 1:
        return errors[0][1]
    finished = len(results) - len(errors)
    listed = "; ".join(f"{label}: {error}" for label, error in errors)
    return listed + (f" (the other {finished} jobs finished)" if finished else "")


def _evaluate(settings: EvaluationSettings, jobs: list[EvalJob], pool, progress: RunProgress, jobs_cache: Path,
              run_dir: Path, force: bool, outcome: RunOutcome, failed_detect: set[str],
              title: str = "evaluating", part: str = "evaluate") -> None:
    """Evaluate ``jobs`` under ``settings`` into the run directory; counts and failures go to ``outcome``;
    ``part`` names the run's share of work they are (:mod:`omnibench.runner.eta`)."""
    settings_json = settings.model_dump(mode="json")
    todo = []
    for job in jobs:
        if failed_detect.intersection(job.detect_jobs):
            continue
        if not force and _reuse(job.job_id, jobs_cache, run_dir, progress):
            outcome.reused += 1
        else:
            todo.append(job)
    progress.stage(title, len(todo))
    progress.estimate.begin(part, sum(progress.estimate.evaluation_work(j.detect_jobs) for j in todo))
    by_id = {j.job_id: j for j in todo}
    for job in todo:
        if force:
            shutil.rmtree(jobs_cache / job.job_id, ignore_errors=True)
            shutil.rmtree(rundir.job_dir(run_dir, job.job_id), ignore_errors=True)
        progress.job_started(job.job_id, job.title, 0, progress.estimate.evaluation_work(job.detect_jobs))
        detect_dirs = [str(rundir.job_dir(run_dir, d)) for d in job.detect_jobs]
        pool.submit(job.job_id, work.evaluate, job, detect_dirs, str(jobs_cache / job.job_id), settings_json)
    for key, done, error in pool.results():
        _raise_storage(error)
        job = by_id[key]
        if error is not None:
            outcome.failures.append(Failure(key, job.clip.clip_id, f"evaluation of {job.detector.label}", describe(error)))
            progress.job_finished(key, False, describe(error))
            continue
        rundir.place_job(jobs_cache / key, rundir.job_dir(run_dir, key))
        outcome.computed += 1
        progress.job_finished(key, True, seconds=done.seconds)


def _recorded_paths(loaded: LoadedConfig, clips: list[ClipRef]) -> dict[str, str]:
    """Clip id -> its path as the config writes it, for the clips whose path came from the environment (``jobs.json``
    records it by name: ``docs/guarantees.md``, Containment); ``clips`` are in config order."""
    out = {}
    for i, ref in enumerate(clips):
        text = loaded.written_at("clips", i, ref.kind) if ref.kind in ("manifest", "path") else None
        if text is not None:
            out[ref.clip_id] = text
    return out


def _combine(loaded: LoadedConfig, plan: Plan, run_dir: Path, outcome: RunOutcome,
             recorded: dict[str, str] | None = None, progress: RunProgress | None = None,
             pool=None) -> tuple[Any, _Writing]:
    """The run's combined evaluation with its claims, and the writing of ``metrics.json`` then ``jobs.json``
    (started, not waited for)."""
    from omnibench.evaluation.api import combine

    step = progress.step if progress is not None else (lambda phase, what: None)
    # the parts made on the executor start first (they read their own evaluations); plan order, never completion
    # order, for the results: they do not depend on scheduling
    elsewhere = _combine_on(pool, plan, run_dir, loaded.config.evaluation, step) if pool is not None else None
    step("combining", f"reading {len(plan.eval_jobs)} job evaluations")
    try:
        # the executor combines the counts: the runner needs only each evaluation's labels and clip
        evaluations = rundir.job_evaluations(run_dir, [job.job_id for job in plan.eval_jobs],
                                             counts=elsewhere is None)
        if not evaluations:
            raise OmnibenchError(loaded.source, "no job finished; nothing to evaluate")
        step("combining", f"summing the counts of {len(evaluations)} evaluations and bootstrapping the intervals")
        result = combine(evaluations, loaded.config.evaluation,
                         step=lambda what: step("combining", f"bootstrapping the intervals: {what}"),
                         by_clip=elsewhere.by_clip if elsewhere is not None else None,
                         methods=elsewhere.methods if elsewhere is not None else None)
    except BaseException:
        if elsewhere is not None:
            elsewhere.drain()  # the parts still running
        raise
    step("combining", "deciding the claims of [P]")
    result = decide_claims(result, loaded.config.paper_roles, _load_of(run_dir))
    step("combining", "writing metrics.json")
    detect = [DetectEntry(j.job_id, j.clip.clip_id, j.detector.label, tuple(t.label for t in j.trackers),
                          j.chunk_index) for j in plan.detect_jobs]
    evaluate = [EvalJobEntry(j.job_id, j.clip.clip_id, j.detector.label, j.detector.name,
                             tuple(t.label for t in j.trackers), tuple(j.detect_jobs)) for j in plan.eval_jobs]
    clips = [ClipEntry(c.clip_id, c.kind, (recorded or {}).get(c.clip_id, c.path), c.format) for c in plan.clips]
    failures = list(outcome.failures)  # those of now: the readings add theirs to the manifest

    def write() -> None:
        rundir.write_metrics(run_dir, result)
        rundir.write_index(run_dir, detect=detect, evaluate=evaluate, clips=clips, failures=failures)

    return result, _Writing(write)


class _Writing:
    """Files written in a thread while the run goes on: ``metrics.json`` and ``jobs.json`` after the combination
    (about half a second of JSON for the main job), during which the readings' jobs start on the workers.

    :meth:`wait` waits for the files and raises the error of their writing, if any; leaving the ``with`` block
    waits too (raising that error unless the block itself raises), so the run's files are in place, or their
    error raised, before the run records its end.
    """

    def __init__(self, write: Callable[[], None]) -> None:
        from concurrent.futures import ThreadPoolExecutor

        pool = ThreadPoolExecutor(1, thread_name_prefix="omnibench-metrics")
        self._done = pool.submit(write)
        pool.shutdown(wait=False)

    def wait(self) -> None:
        """Wait for the files; raise the error of their writing."""
        self._done.result()

    def __enter__(self) -> _Writing:
        return self

    def __exit__(self, kind: type[BaseException] | None, *_: object) -> None:
        if kind is None:
            self.wait()
            return
        with suppress(Exception):  # the block's own exception goes on
            self.wait()


class _CombinedElsewhere:
    """A run's combination made on the executor, one job per detector (``work.combine_detector``: its labels'
    run-wide methods and clip-by-clip parts), collected as the jobs finish."""

    def __init__(self, pool, step, detectors: list[str]) -> None:
        self._pool, self._step, self._detectors = pool, step, detectors
        self._done: dict[str, work.DetectorParts] | None = None

    def _collect(self) -> dict[str, work.DetectorParts]:
        if self._done is None:
            done: dict[str, work.DetectorParts] = {}
            for k, (key, value, error) in enumerate(self._pool.results(), 1):
                _raise_storage(error)
                if error is not None:
                    raise error
                done[key] = value
                self._step("combining", f"bootstrapping the intervals: {key} ({k}/{len(self._detectors)})")
            self._done = done
        return self._done

    def methods(self) -> dict[str, Any]:
        """``method label -> MethodEvaluation`` of every detector's labels (``combine`` orders them)."""
        done = self._collect()
        return {label: m for d in self._detectors for label, m in done[f"methods of {d}"].methods.items()}

    def by_clip(self) -> dict[str, dict[str, Any]]:
        """``clip -> (method label -> MethodEvaluation)`` of every detector's labels (``combine`` orders them)."""
        out: dict[str, dict[str, Any]] = {}
        for d in self._detectors:
            for clip, methods in self._collect()[f"methods of {d}"].by_clip.items():
                out.setdefault(clip, {}).update(methods)
        return out

    def drain(self) -> None:
        """Wait for the jobs still running (after an error)."""
        if self._done is None:
            for _ in self._pool.results():
                pass


def _combine_on(pool, plan: Plan, run_dir: Path, settings: EvaluationSettings, step) -> _CombinedElsewhere | None:
    """Start the run's combination on the executor, one job per detector (its labels over all clips and clip by
    clip, from its evaluations read once), and return what collects it; None with one worker or one clip (the
    runner's process combines everything itself). A worker reads the finished evaluations among its job's."""
    clips = list(dict.fromkeys(j.clip.clip_id for j in plan.eval_jobs))
    if pool.workers < 2 or len(clips) < 2:
        return None
    settings_json = settings.model_dump(mode="json")
    detectors = list(dict.fromkeys(j.detector.label for j in plan.eval_jobs))
    for detector in detectors:
        ids = [j.job_id for j in plan.eval_jobs if j.detector.label == detector]
        pool.submit(f"methods of {detector}", work.combine_detector, str(run_dir), ids, settings_json)
    return _CombinedElsewhere(pool, step, detectors)


def _load_of(run_dir: Path) -> tuple[float | None, int | None]:
    """The load average and CPU count the manifest recorded after the detectors ran (None, None if not)."""
    manifest = Manifest.load(run_dir)
    return manifest.load_average, manifest.cpus


def _combine_readings(requests: list[CombineRequest], pool, progress: RunProgress, run_dir: Path) -> dict[str, str | None]:
    """Combine each reading's evaluations into its ``metrics.json`` on the executor; reading id -> error or None."""
    progress.stage("combining readings", len(requests))
    for req in requests:
        progress.job_started(req.reading, f"combine reading {req.reading}", 0)
        pool.submit(req.reading, work.combine_evaluations, str(run_dir), list(req.jobs),
                    req.settings.model_dump(mode="json"), str(req.out_dir))
    errors: dict[str, str | None] = {}
    for key, seconds, error in pool.results():
        _raise_storage(error)
        errors[key] = None if error is None else describe(error)
        progress.job_finished(key, error is None, errors[key] or "", seconds=seconds)
    return errors


def _reuse_clip(ref: ClipRef, clips_cache: Path, progress: RunProgress) -> bool:
    """True if the cached synthetic clip of ``ref`` is complete and verified; a damaged one is removed with a warning."""
    folder = clips_cache / ref.key
    if not folder.exists():
        return False
    problem = rundir.job_problem(folder, rundir.CLIP_RECORD)
    if problem is None:
        return True
    progress.warn(f"clip {ref.clip_id}: {folder} is corrupt or incomplete ({problem}); generating it again")
    shutil.rmtree(folder, ignore_errors=True)
    return False


def _reuse(job_id: str, jobs_cache: Path, run_dir: Path, progress: RunProgress) -> bool:
    """True if a verified finished job is in the run directory already, or in the cache (then copied in).

    A job folder whose files do not match the checksums and row counts of its ``job.json`` is
    removed with a one-line warning naming the job, and the job is recomputed.
    """
    placed = rundir.job_dir(run_dir, job_id)
    for folder in (placed, jobs_cache / job_id):
        if not rundir.is_finished_job(folder):
            continue
        problem = rundir.job_problem(folder)
        if problem is None:
            if folder != placed:
                rundir.place_job(folder, placed)
            return True
        progress.warn(f"job {job_id}: {folder} is corrupt ({problem}); recomputing it")
        shutil.rmtree(folder, ignore_errors=True)
    shutil.rmtree(placed, ignore_errors=True)
    return False


def _raise_storage(error: BaseException | None) -> None:
    """Stop the run on a job's StorageError (its outputs cannot be written: nor can the next job's)."""
    if isinstance(error, StorageError):
        raise error


def _drain(queue: Any, progress: RunProgress) -> None:
    if queue is None:
        return
    while True:
        try:
            key, done = queue.get_nowait()
        except Exception:
            return
        progress.frames(key, done)
