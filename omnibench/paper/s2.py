"""[S2]'s results as data: its classifier table, its four track-success tables and its claims (``docs/s2.md``).

[S2] (the aerial-robot paper) reports the accuracy of its vehicle / non-vehicle classifier (Sec. IV-A: 87.5 %
true positive, 90 % true negative, 88.9 % average) and, per video, the objects tracked successfully
without and with the classifier on a still and on a moving camera (Sec. IV-B). :class:`S2View` holds
what a run measured of both; :data:`S2_CLAIMS` are [S2]'s claims about them, each decided by its rule
with the verdict steps of :mod:`omnibench.paper.verdicts` into the same four verdicts and
:class:`~omnibench.evaluation.claims.Claim` records as [P]'s (a claim set of its own, decided by
:func:`decide_s2`; [P]'s engine is not involved).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal, Protocol

import numpy as np

from omnibench.evaluation.bootstrap import cell_rng
from omnibench.evaluation.claims import Claim, Measured, Verdict
from omnibench.evaluation.intervals import rate_interval
from omnibench.paper.verdicts import Step, at_least, at_most, combine, compare

#: [S2] Sec. IV-A's classifier figures: true-positive, true-negative rate and their average.
PAPER_CLASSIFIER = {"true_positive": 0.875, "true_negative": 0.90, "average": 0.889}
#: [S2] Sec. IV-B's tables: (success, total) per video, by (camera, classifier).
PAPER_TRACKS: dict[tuple[str, bool], tuple[tuple[int, int], ...]] = {
    ("still", False): ((6, 6), (12, 13), (8, 9)),
    ("moving", False): ((8, 10), (9, 12), (8, 11)),
    ("still", True): ((6, 6), (11, 13), (9, 9)),
    ("moving", True): ((9, 10), (11, 12), (9, 11)),
}
#: "about 88.9 %" ([S2] Sec. IV-A) is reproduced within this many points either way (RECON).
ABOUT = 0.10
Camera = Literal["still", "moving"]


@dataclass(frozen=True)
class ClipCount:
    """One clip's objects: tracked successfully, and counted."""

    clip_id: str
    success: int
    total: int


@dataclass(frozen=True)
class ClassifierCounts:
    """The classifier's test confusion: vehicles kept of vehicles, non-vehicles dropped of non-vehicles."""

    label: str
    kept_vehicles: int
    vehicles: int
    dropped_others: int
    others: int
    train_vehicles: int = 0
    train_others: int = 0


@dataclass(frozen=True)
class S2View:
    """What a run measured of [S2]'s tables.

    Parameters
    ----------
    classifier : ClassifierCounts or None
        The test confusion of the classifier (None: the run trained none).
    cells : dict
        ``(camera, with classifier)`` -> the per-clip counts of that cell (a cell the run lacks is absent).
    seed, resamples, confidence : int, int, float
        The evaluation's bootstrap settings.
    """

    classifier: ClassifierCounts | None
    cells: dict[tuple[str, bool], list[ClipCount]] = field(default_factory=dict)
    seed: int = 0
    resamples: int = 1000
    confidence: float = 0.95

    def classifier_rates(self) -> dict[str, Measured]:
        """True-positive, true-negative rate and their average with bootstrap intervals over the test detections."""
        c = self.classifier
        if c is None or c.vehicles == 0 or c.others == 0:
            return {}
        rng = cell_rng(self.seed, f"s2 classifier {c.label}")
        tpr, tnr = c.kept_vehicles / c.vehicles, c.dropped_others / c.others
        draws_tp = rng.binomial(c.vehicles, tpr, self.resamples) / c.vehicles
        draws_tn = rng.binomial(c.others, tnr, self.resamples) / c.others
        q = (100 * (1 - self.confidence) / 2, 100 * (1 + self.confidence) / 2)
        out = {}
        for key, value, draws, n in (("true_positive", tpr, draws_tp, c.vehicles),
                                     ("true_negative", tnr, draws_tn, c.others),
                                     ("average", (tpr + tnr) / 2, (draws_tp + draws_tn) / 2, c.vehicles + c.others)):
            low, high = (np.percentile(draws, q) if self.resamples else (np.nan, np.nan))
            out[key] = Measured(f"{c.label} {key.replace('_', ' ')} rate", float(value), float(low), float(high),
                                unit="%", n=n)
        return out

    def success_rate(self, camera: Camera, classified: bool) -> Measured | None:
        """The summed success rate of one cell, its interval a bootstrap over clips and objects."""
        counts = self.cells.get((camera, classified))
        if not counts or sum(c.total for c in counts) == 0:
            return None
        hits = np.concatenate([np.r_[np.ones(c.success), np.zeros(c.total - c.success)] for c in counts])
        clips = np.concatenate([np.full(c.total, k) for k, c in enumerate(counts)])
        name = f"{camera} camera, {'with' if classified else 'without'} classifier"
        interval = rate_interval(hits.astype(np.int64), np.ones(len(hits), dtype=np.int64), clips,
                                 resamples=self.resamples, confidence=self.confidence,
                                 rng=cell_rng(self.seed, f"s2 tracks {name}"))
        return Measured(f"track success, {name}", float(hits.mean()), interval.low, interval.high, unit="%",
                        n=len(hits))


@dataclass(frozen=True, slots=True)
class S2Decision:
    """A verdict of one of [S2]'s claims with its reason and values."""

    verdict: Verdict
    reason: str
    measured: list[Measured]


class S2Rule(Protocol):
    """What every kind of [S2] claim offers :func:`decide_s2`."""

    def decide(self, view: S2View) -> S2Decision:
        """The verdict of the claim on ``view``."""


def _not_testable(what: str) -> S2Decision:
    return S2Decision("not_testable", f"the run has no {what}", [])


def _decided(steps: Sequence[Step], measured: list[Measured], tail: str = "") -> S2Decision:
    verdict, reason = combine(steps, shown=tail, reversed_=tail, unresolved=tail)
    return S2Decision(verdict, reason, measured)


@dataclass(frozen=True, slots=True)
class About:
    """The classifier's average accuracy is within :data:`ABOUT` of ``figure`` (both bounds)."""

    figure: float

    def decide(self, view: S2View) -> S2Decision:
        """Both interval bounds within ``figure`` +- :data:`ABOUT`."""
        rates = view.classifier_rates()
        if not rates:
            return _not_testable("classifier with test detections of both classes")
        avg = rates["average"]
        steps = [at_least(avg, self.figure - ABOUT), at_most(avg, self.figure + ABOUT)]
        detail = [Measured(m.what, m.value, m.low, m.high, m.unit, n=m.n, role="detail")
                  for k, m in rates.items() if k != "average"]
        return _decided(steps, [avg, *detail], f"RECON: about = within {100 * ABOUT:.0f} points")


@dataclass(frozen=True, slots=True)
class Above:
    """The success rate of cell ``a`` is above that of cell ``b`` (separated intervals)."""

    a: tuple[Camera, bool]
    b: tuple[Camera, bool]

    def decide(self, view: S2View) -> S2Decision:
        """Compare the two cells' success rates."""
        a, b = view.success_rate(*self.a), view.success_rate(*self.b)
        if a is None or b is None:
            missing = self.a if a is None else self.b
            return _not_testable(f"objects in the {missing[0]}-camera cell {'with' if missing[1] else 'without'} "
                                 "classifier")
        return _decided([compare(a, b, "above")], [a, b])


@dataclass(frozen=True, slots=True)
class S2ClaimSpec:
    """One claim of [S2]: id, sentence, where [S2] makes it, its rule."""

    id: str
    sentence: str
    source: str
    rule: S2Rule


#: [S2]'s claims that a run can test, in the order of its text.
S2_CLAIMS: tuple[S2ClaimSpec, ...] = (
    S2ClaimSpec("s2_classifier_accuracy", "the classifier reaches about 88.9 % accuracy", "[S2] Sec. IV-A",
                About(PAPER_CLASSIFIER["average"])),
    S2ClaimSpec("s2_tracking_falls_moving", "tracking falls on a moving camera", "[S2] Sec. IV-B, V",
                Above(("still", False), ("moving", False))),
    S2ClaimSpec("s2_classifier_improves_moving", "the classifier improves moving-camera tracking",
                "[S2] Sec. IV-B, V", Above(("moving", True), ("moving", False))),
)


def decide_s2(view: S2View, specs: Sequence[S2ClaimSpec] = S2_CLAIMS) -> list[Claim]:
    """Every claim of ``specs`` decided on ``view``, in order."""
    out = []
    for spec in specs:
        d = spec.rule.decide(view)
        out.append(Claim(spec.id, spec.sentence, spec.source, d.verdict, d.reason, list(d.measured)))
    return out
