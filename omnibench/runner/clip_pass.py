"""One pass over a clip's frames feeding every detect job of a :class:`~omnibench.runner.plan.ClipPass`.

[P] Fig. 6 (front end -> foreground -> back end); ``docs/internals.md``, Runner. Each frame is
read once. The front end (gamma, ERP conversion, processing size, grayscale:
:mod:`omnibench.detectors.frontend`) runs once per frame for each distinct
:class:`~omnibench.detectors.frontend.FrontEndSettings` of the pass, and its
:class:`~omnibench.detectors.frontend.PreparedFrame` is handed to every detector with those
settings; a detector without settings receives the raw frame. A foreground group (jobs whose
detectors differ only in back-end parameters) runs its first detector's foreground model once
and every member's back end on it. Trackers run per job on that job's outputs.

Each job keeps its own state, records and failure: an exception in a job's back end, trackers
or records fails that job only; one in a group's foreground model fails the jobs of that group;
one in a shared front end the jobs that read it. The others carry on to the end of the clip.
Memory: one frame and its prepared images at a time, plus what the detectors and the records hold.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from functools import partial
from typing import Any

from omnibench.clips.model import Clip
from omnibench.detectors.base import Detector, DetectorOutput
from omnibench.detectors.frontend import FRONT_END_STAGES, FrontEnd, FrontEndSettings, PreparedFrame
from omnibench.detectors.pipeline import Foreground, PipelineDetector
from omnibench.evaluation.pixel import ScoredLabels, mask_size
from omnibench.records import JobRecorder
from omnibench.runner.failures import describe
from omnibench.runner.plan import ClipPass, DetectJob


class Member:
    """One detect job of a pass: its detector, trackers, records and, once it failed, why.

    Parameters
    ----------
    job : DetectJob
        The job.
    clip : Clip
        The opened clip.
    stop : int
        End of the recorded frame range (the job's ``stop`` capped by the clip's length).
    """

    def __init__(self, job: DetectJob, clip: Clip, stop: int) -> None:
        from omnibench import registry

        self.job, self.clip, self.stop = job, clip, stop
        self.rec: JobRecorder | None = JobRecorder()
        self.pixel_rows: list[tuple] = []
        self.meta: dict[str, Any] = {}
        self.error: str | None = None
        #: This job's own calls plus its equal share of each shared computation it used (seconds).
        self.share_seconds = 0.0
        self.detector: Detector | None = None
        self.trackers: list[Any] = []
        self.track_recs: list[JobRecorder] = []
        try:
            self.detector = job.detector.create()
            self.trackers = [registry.trackers.create(t.name, t.params) for t in job.trackers]
        except Exception as exc:
            self.fail(exc)
            return
        self.track_recs = [JobRecorder() for _ in self.trackers]

    @property
    def alive(self) -> bool:
        """True until the job failed."""
        return self.error is None

    def fail(self, reason: BaseException | str) -> None:
        """Mark the job failed (the first reason is kept, an exception as its one-line description) and drop its records."""
        if self.error is None:
            self.error = reason if isinstance(reason, str) else describe(reason)
        self.rec = None
        self.track_recs = []
        self.pixel_rows = []

    def reset(self) -> None:
        """Start the clip: reset the detector and the trackers."""
        self.detector.reset(self.clip.info)
        for tr in self.trackers:
            tr.reset(self.clip.info)

    def handle(self, out: DetectorOutput, shared_by: dict[str, int], labels: PassLabels | None) -> None:
        """Record one output (in the recorded range), feed it to the trackers and record their tracks."""
        f = out.frame_index
        record = self.job.start <= f < self.stop
        if not self.meta:
            self.meta.update(image_size=list(out.image_size), periodic=bool(out.periodic))
        if record:
            self.rec.add_detections(out, shared_by)
            if labels is not None:
                scored = labels.at(f, mask_size(out.mask, labels.where(f)))
                if scored is not None:
                    self.pixel_rows.append(scored.confusion(f, out.mask, labels.where(f)))
        for tr, trec in zip(self.trackers, self.track_recs, strict=True):
            t0 = time.perf_counter()
            states = tr.update(out)
            ms = (time.perf_counter() - t0) * 1000.0
            if record:
                trec.add_tracks(f, states, ms)


class Group:
    """A foreground group of a pass: its members, the first one's detector computing the foreground.

    Parameters
    ----------
    members : list of Member
        The group's jobs, the one whose detector computes the foreground first.
    stop : int
        End of the recorded range.
    n : int
        Frames the run uses from the clip.

    Attributes
    ----------
    settings : FrontEndSettings or None
        The first detector's :attr:`~omnibench.detectors.base.Detector.front_end_settings`: the
        group is fed prepared frames of those settings, or raw frames when None.
    feed_stop : int
        Frames are fed up to here: ``stop`` plus the first detector's look-ahead, within the clip.
    """

    def __init__(self, members: list[Member], stop: int, n: int) -> None:
        self.members = members
        primary = members[0].detector
        self.settings: FrontEndSettings | None = primary.front_end_settings if primary is not None else None
        self.feed_stop = min(n, stop + primary.latency) if primary is not None else 0

    @property
    def primary(self) -> Detector:
        """The detector whose foreground model the group uses (the first job's)."""
        return self.members[0].detector

    @property
    def live(self) -> list[Member]:
        """The members that have not failed."""
        return [m for m in self.members if m.alive]

    def feeds(self, frame_index: int) -> bool:
        """True if the group is fed this frame (it is alive and the frame is before its feed stop)."""
        return frame_index < self.feed_stop and any(m.alive for m in self.members)

    def fail(self, reason: BaseException | str) -> None:
        """Fail every member (the shared foreground or front end raised)."""
        for m in self.members:
            m.fail(reason)

    def step(self, frame: Any, frame_index: int, prepared: PreparedFrame | None, front_users: Callable[[int], int],
             labels: PassLabels | None) -> None:
        """Feed one frame (``prepared`` for a group with settings) and hand the outputs to the members.

        ``front_users(f)`` is the number of jobs that read the prepared frame ``f`` (an output may be
        of an earlier frame than the one fed: look-ahead).
        """
        if len(self.members) == 1:
            member = self.members[0]
            t0 = time.perf_counter()
            try:
                out = member.detector.process(frame, frame_index) if prepared is None \
                    else member.detector.process_prepared(prepared)
                if out is not None:
                    member.handle(out, self._front_shared(out, front_users(out.frame_index)), labels)
            except Exception as exc:
                member.fail(exc)
            member.share_seconds += time.perf_counter() - t0
            return
        t0 = time.perf_counter()
        try:
            result = self._foreground(frame, frame_index, prepared)
        except Exception as exc:
            self.fail(exc)
            return
        self._backends(result, time.perf_counter() - t0, front_users, labels)

    def flush(self, front_users: Callable[[int], int], labels: PassLabels | None) -> None:
        """Hand the outputs a look-ahead detector still holds at the end of the clip to the members."""
        if len(self.members) == 1:
            member = self.members[0]
            t0 = time.perf_counter()
            try:
                for out in member.detector.flush():
                    member.handle(out, self._front_shared(out, front_users(out.frame_index)), labels)
            except Exception as exc:
                member.fail(exc)
            member.share_seconds += time.perf_counter() - t0
            return
        t0 = time.perf_counter()
        try:
            results = self.primary.flush_foreground()
        except Exception as exc:
            self.fail(exc)
            return
        seconds = (time.perf_counter() - t0) / max(1, len(results))
        for result in results:
            self._backends(result, seconds, front_users, labels)

    def _foreground(self, frame: Any, frame_index: int, prepared: PreparedFrame | None) -> Foreground | None:
        primary = self.primary
        if prepared is not None and isinstance(primary, PipelineDetector):
            return primary.foreground_of(prepared)
        return primary.foreground_pass(frame, frame_index)

    def _backends(self, result: Foreground | None, foreground_seconds: float, front_users: Callable[[int], int],
                  labels: PassLabels | None) -> None:
        live = self.live
        for member in live:
            member.share_seconds += foreground_seconds / len(live)
        if result is None:
            return
        shared_by = dict.fromkeys(result.stage_ms, len(live))
        if self.settings is not None:
            shared_by.update(dict.fromkeys(FRONT_END_STAGES & set(result.stage_ms), front_users(result.frame_index)))
        for member in live:
            t0 = time.perf_counter()
            try:
                member.handle(member.detector.backend_pass(result), shared_by, labels)
            except Exception as exc:
                member.fail(exc)
            member.share_seconds += time.perf_counter() - t0

    def _front_shared(self, out: DetectorOutput, front_users: int) -> dict[str, int]:
        if self.settings is None:
            return {}
        return dict.fromkeys(FRONT_END_STAGES & set(out.stage_ms), front_users)


class SharedFrontEnds:
    """The pass's front ends, one per distinct setting, and how many jobs read each prepared frame.

    Parameters
    ----------
    groups : list of Group
        The pass's groups; those with settings get a front end.
    clip : Clip
        The clip (its info resets the front ends).
    lookback : int
        Frames of prepared-frame users to remember (the largest detector latency): a look-ahead
        detector reports a frame's front-end times one frame later.
    """

    def __init__(self, groups: list[Group], clip: Clip, lookback: int) -> None:
        self.fronts: dict[FrontEndSettings, FrontEnd] = {}
        self.failed: dict[FrontEndSettings, BaseException] = {}
        self.lookback = lookback
        self._users: dict[FrontEndSettings, dict[int, int]] = {}
        for settings in dict.fromkeys(g.settings for g in groups if g.settings is not None):
            try:
                front = FrontEnd.of(settings)
                front.reset(clip.info)
            except Exception as exc:
                self.failed[settings] = exc
                continue
            self.fronts[settings] = front
            self._users[settings] = {}

    def prepare(self, groups: list[Group], frame: Any, frame_index: int) -> dict[FrontEndSettings, PreparedFrame]:
        """The prepared frame of every setting the ``groups`` fed this frame read (once each).

        A front end that raises fails the groups that read it (and is not used again).
        """
        out: dict[FrontEndSettings, PreparedFrame] = {}
        for settings, front in list(self.fronts.items()):
            readers = [g for g in groups if g.settings == settings]
            if not readers:
                continue
            users = sum(len(g.live) for g in readers)
            t0 = time.perf_counter()
            try:
                out[settings] = front.prepare_frame(frame, frame_index)
            except Exception as exc:
                del self.fronts[settings]
                self.failed[settings] = exc
                for g in readers:
                    g.fail(exc)
                continue
            share = (time.perf_counter() - t0) / users
            for g in readers:
                for m in g.live:
                    m.share_seconds += share
            seen = self._users[settings]
            seen[frame_index] = users
            for old in [k for k in seen if k < frame_index - self.lookback]:
                del seen[old]
        return out

    def users(self, settings: FrontEndSettings | None, frame_index: int) -> int:
        """How many jobs read the prepared frame of ``settings`` at ``frame_index`` (1 if none was recorded)."""
        if settings is None:
            return 1
        return self._users.get(settings, {}).get(frame_index, 1)


def open_groups(unit: ClipPass, clip: Clip, stop: int, n: int) -> list[Group]:
    """The pass's groups with fresh, reset members.

    A job whose detector or trackers cannot be created or reset fails alone, unless its detector is
    the one computing its group's foreground: then the group fails. Each group's first detector is
    reset last (its model is the one used).
    """
    groups = []
    for shared in unit.groups:
        members = [Member(job, clip, stop) for job in shared.jobs]
        for member in members[::-1]:
            if member.alive:
                try:
                    member.reset()
                except Exception as exc:
                    member.fail(exc)
        group = Group(members, stop, n)
        if not members[0].alive:  # no foreground for the group
            group.fail(members[0].error)
        groups.append(group)
    return groups


def run_pass(unit: ClipPass, clip: Clip, stop: int, n: int, frames: Iterator[Any],
             progress: Callable[[int], None] | None = None) -> list[Member]:
    """Feed the clip's frames to the pass's groups; return every job's member (failed ones say why).

    Parameters
    ----------
    unit : ClipPass
        The jobs (one clip and frame range).
    clip : Clip
        The opened clip.
    stop : int
        End of the recorded range (capped by the clip's length ``n``).
    n : int
        Frames the run uses from the clip.
    frames : iterator of ndarray
        The clip's frames from the first.
    progress : callable or None
        Called with the number of frames fed so far, every 25 frames and at the end.
    """
    groups = open_groups(unit, clip, stop, n)
    members = [m for g in groups for m in g.members]
    warmup = unit.jobs[0].warmup_start
    lookback = max((g.primary.latency for g in groups if g.feed_stop), default=0)
    labels = PassLabels(clip, lookback) if clip.label_mask is not None else None
    fronts = SharedFrontEnds([g for g in groups if g.feed_stop], clip, lookback)
    for g in groups:
        if g.settings in fronts.failed:
            g.fail(fronts.failed[g.settings])
    feed_stop = max((g.feed_stop for g in groups), default=0)
    fed = 0
    for i, frame in enumerate(frames):
        fed_groups = [g for g in groups if g.feeds(i)]
        if i >= feed_stop or not fed_groups:
            break
        if i < warmup:
            continue
        prepared = fronts.prepare(fed_groups, frame, i)
        for g in fed_groups:
            if g.settings is not None and g.settings not in prepared:
                continue  # its front end failed this frame (the group failed with it)
            g.step(frame, i, prepared.get(g.settings), partial(fronts.users, g.settings), labels)
        fed += 1
        if progress is not None and fed % 25 == 0:
            progress(fed)
    for g in groups:
        if g.feed_stop >= n and any(m.alive for m in g.members):
            g.flush(partial(fronts.users, g.settings), labels)
    if progress is not None:
        progress(fed)
    return members


class PassLabels:
    """The scored label pixels of a pass's recent frames: each label image read and prepared once per mask size.

    Every job of the pass scores its masks of frame ``f`` against the same label image and ROI
    (:class:`~omnibench.evaluation.pixel.ScoredLabels`); a look-ahead detector's outputs trail the
    others' by its latency, so the frames of the last ``lookback + 1`` frames are kept.

    Parameters
    ----------
    clip : Clip
        The clip (its ``label_mask`` and ``roi``).
    lookback : int
        The largest detector latency of the pass.
    """

    def __init__(self, clip: Clip, lookback: int) -> None:
        self.clip, self.lookback = clip, int(lookback)
        self._scored: dict[tuple[int, tuple[int, int]], ScoredLabels | None] = {}

    @property
    def held_frames(self) -> list[int]:
        """The frames whose scored labels are held (at most ``lookback + 1`` consecutive ones)."""
        return sorted({frame for frame, _ in self._scored})

    def where(self, frame: int) -> str:
        """The place named by an error about the labels or masks of ``frame``."""
        return f"{self.clip.info.source} frame {frame}"

    def at(self, frame: int, size: tuple[int, int]) -> ScoredLabels | None:
        """The scored pixels of ``frame``'s labels at mask size ``size = (w, h)``; None when it has no label image.

        Raises
        ------
        OmnibenchError
            When the label image cannot be read or is not a 2-D image (not cached: every job asking fails).
        """
        key = (frame, size)
        if key not in self._scored:
            label_mask = self.clip.label_mask
            labels = label_mask(frame) if label_mask is not None else None
            self._scored[key] = None if labels is None else ScoredLabels.of(labels, self.clip.roi, size,
                                                                               self.where(frame))
            for old in [k for k in self._scored if k[0] < frame - self.lookback]:
                del self._scored[old]
        return self._scored[key]
