"""The claims of [P] Secs. III-A, V and VI, each tested by code on a run's combined metrics.

Every row names one statement of the paper, where it is made, what this run measured (with its
95 % interval where one exists) and a verdict in ``holds`` / ``does_not_hold`` / ``not_testable``
with a one-line reason. Verdicts are decided here from the measured intervals, never typed in:

* an **ordering** ("A has fewer false positives than B") holds only where the intervals separate
  (A's upper bound below B's lower bound); overlapping intervals do not demonstrate it;
* a **level** ("very high", "high") holds when the lower bound reaches the threshold, does not hold when
  the upper bound stays below it, and is not testable (inconclusive at this sample size) in between;
* a **tolerance** on a figure [P] gives without an interval (1.67 px, 1.8 %, 28 ms) holds when the
  measured value is within it.

The thresholds are RECON: [P] gives words, not numbers, for them (:data:`VERY_HIGH`, :data:`HIGH`,
:data:`PAPER_FIGURE_TOLERANCE`, :data:`LIGHTING_MARGIN`). A claim whose methods, objects or frames are
missing from the run is ``not_testable`` with the reason (e.g. the main job has no sharp lighting change:
``configs/stress.yaml`` runs ``sunny_clouds``).

The input is the ``methods`` mapping of ``metrics.json`` (``docs/metrics.md``), so claims can be
recomputed from any stored run. Motion-state and lighting sections are used when present; without them
a claim falls back to all objects (and says so) or is not testable.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

from omnibench.evaluation.intervals import MIN_UNITS

Verdict = Literal["holds", "does_not_hold", "not_testable"]
#: Why a measured value has no interval (``docs/metrics.md``, Intervals).
NO_INTERVAL = f"no interval (bootstrap 0, or fewer than {MIN_UNITS} independent units)"

#: "very high detection rates" ([P] Sec. V-B, Fig. 16), RECON: a detection rate of at least 90 %.
VERY_HIGH = 0.90
#: "high detection rates" of vehicles at 30 m ([P] Sec. V-B), RECON: at least 80 %.
HIGH = 0.80
#: A figure [P] states without an interval is reproduced when the measured value is at most this many
#: times the paper's (RECON; pixel figures also depend on the image size, which differs from [P]'s 640x480).
PAPER_FIGURE_TOLERANCE = 2.0
#: "robust to sharp light changes" ([P] Sec. III-A), RECON: the FP rate during lighting events is at most
#: this much above the steady-light FP rate (upper bound of the event rate against the steady upper bound).
LIGHTING_MARGIN = 0.05
#: The four methods of [P] Table 1 and Fig. 19, by detector name, in the paper's claimed FP order.
PAPER_METHODS = ("proposed", "con3", "con2", "con1")
#: The frame-subtraction method that [P] Sec. III-A says cannot detect waiting pedestrians.
FRAME_SUBTRACTION = "frame_difference"


@dataclass(frozen=True, slots=True)
class Measured:
    """One measured value of a claim: who, what, the value and its interval (NaN when there is none)."""

    what: str
    value: float
    low: float = math.nan
    high: float = math.nan
    unit: str = ""
    n: int | None = None

    def text(self) -> str:
        """``what: value [low, high]`` in the unit (percent for fractions)."""
        return f"{self.what}: {_fmt(self.value, self.unit)}{_interval(self)}"


@dataclass(frozen=True, slots=True)
class Claim:
    """One claim of [P] with its computed verdict (a row of ``metrics.json``'s ``claims``).

    ``timing`` marks a claim decided by measured time, which varies between machines and runs
    (every other verdict is a function of the config and seed alone).
    """

    id: str
    claim: str
    source: str
    verdict: Verdict
    reason: str
    measured: list[Measured] = field(default_factory=list)
    timing: bool = False

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (NaN kept; the writer turns it into null)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Claim:
        """Rebuild a claim from :meth:`to_dict` output (nulls read back as NaN)."""
        measured = [Measured(**{k: (math.nan if v is None and k in ("value", "low", "high") else v)
                                for k, v in m.items()}) for m in data.get("measured", [])]
        return cls(id=data["id"], claim=data["claim"], source=data["source"], verdict=data["verdict"],
                   reason=data["reason"], measured=measured, timing=bool(data.get("timing", False)))


@dataclass(frozen=True, slots=True)
class ClaimContext:
    """What the claims need beyond the metrics: the frame interval of the run's clips, in ms (None if mixed)."""

    frame_interval_ms: float | None = None


def evaluate_claims(methods: Mapping[str, Mapping[str, Any]], context: ClaimContext | None = None) -> list[Claim]:
    """Every claim of [P] tested on a run's combined metrics.

    Parameters
    ----------
    methods : mapping
        ``metrics.json``'s ``methods``: method label -> its metrics mapping.
    context : ClaimContext, optional
        Facts about the clips (frame interval).

    Returns
    -------
    list of Claim
        In the order of the paper's text.
    """
    context = context or ClaimContext()
    index = _MethodIndex(methods)
    return _with_reading_agreement([
        _fp_ordering(index, "fp_rate", "paper"),
        _fp_ordering(index, "fp_rate_one_to_one", "strict"),
        _detection_highest_per_bin(index),
        _very_high_within_25m(index),
        _vehicles_to_30m(index),
        _position_difference(index),
        _matching_error(index),
        _real_time(index, context),
        _robust_to_light(index),
        _waiting_pedestrians(index),
    ])


def _with_reading_agreement(claims: list[Claim]) -> list[Claim]:
    """Say in both Table 1 rows when the paper and strict FP readings give different verdicts ([P] Table 1)."""
    by_id = {c.id: c for c in claims}
    paper, strict = by_id.get("table1_fp_order"), by_id.get("table1_fp_order_strict")
    if paper is None or strict is None or paper.verdict == strict.verdict or "not_testable" in (
            paper.verdict, strict.verdict):
        return claims
    note = f" (the paper reading {paper.verdict}, the strict one-to-one reading {strict.verdict})"
    return [_replace_reason(c, c.reason + note) if c.id in (paper.id, strict.id) else c for c in claims]


# --------------------------------------------------------------------------------------------- helpers


class _MethodIndex:
    """Methods of a run by detector name: detector-only entries, and detector + tracker entries."""

    def __init__(self, methods: Mapping[str, Mapping[str, Any]]) -> None:
        self.detectors: dict[str, tuple[str, Mapping[str, Any]]] = {}
        self.tracked: dict[tuple[str, str], tuple[str, Mapping[str, Any]]] = {}
        for label, method in methods.items():
            detector, tracker = method.get("detector"), method.get("tracker")
            if tracker is None:
                self.detectors.setdefault(detector, (label, method))
            else:
                self.tracked.setdefault((detector, tracker), (label, method))

    def detector(self, name: str) -> tuple[str, Mapping[str, Any]] | None:
        return self.detectors.get(name)

    def tracker_on(self, detector: str, tracker: str) -> tuple[str, Mapping[str, Any]] | None:
        return self.tracked.get((detector, tracker))


def _cell(method: Mapping[str, Any], cls: str, bin_name: str, state: str = "moving") -> tuple[Mapping | None, bool]:
    """A detection-rate frame-level cell for moving objects (or all objects when no motion state exists).

    Returns the cell (None when absent) and whether it is restricted to the requested motion state.
    """
    by_motion = method.get("motion_detection_rate") or {}
    if by_motion:
        cell = ((by_motion.get(state) or {}).get(cls) or {}).get(bin_name)
        return (cell or {}).get("frame"), True
    if state != "moving":
        return None, False
    cell = ((method.get("detection_rate") or {}).get(cls) or {}).get(bin_name)
    return (cell or {}).get("frame"), False


def _measure(what: str, cell: Mapping[str, Any] | None, unit: str = "%") -> Measured | None:
    if not cell or not cell.get("total"):
        return None
    return Measured(what, _num(cell.get("rate")), _num(cell.get("low")), _num(cell.get("high")), unit,
                    n=int(cell["total"]))


def _num(value: Any) -> float:
    return math.nan if value is None else float(value)


def _fmt(value: float, unit: str) -> str:
    if math.isnan(value):
        return "n/a"
    if unit == "%":
        return f"{100 * value:.1f} %"
    return f"{value:.2f} {unit}".rstrip()


def _interval(m: Measured) -> str:
    if math.isnan(m.low) or math.isnan(m.high):
        return ""
    if m.unit == "%":
        return f" [{100 * m.low:.1f}, {100 * m.high:.1f}]"
    return f" [{m.low:.2f}, {m.high:.2f}]"


def _has_interval(m: Measured) -> bool:
    return not (math.isnan(m.low) or math.isnan(m.high))


def _separated_below(a: Measured, b: Measured) -> bool:
    """A is below B with separated intervals."""
    return _has_interval(a) and _has_interval(b) and a.high < b.low


def _replace_reason(claim: Claim, reason: str) -> Claim:
    return Claim(claim.id, claim.claim, claim.source, claim.verdict, reason, claim.measured, claim.timing)


def _bin_edges(name: str) -> tuple[float, float] | None:
    """``"20-25"`` -> (20, 25); other bin names (``all``, ``unknown``, ``>=35``, ``<5``) -> None."""
    low, sep, high = name.partition("-")
    try:
        return (float(low), float(high)) if sep else None
    except ValueError:
        return None


def _distance_bins(method: Mapping[str, Any], cls: str = "all") -> list[str]:
    names = ((method.get("motion_detection_rate") or {}).get("moving") or method.get("detection_rate") or {})
    bins = [b for b in (names.get(cls) or {}) if _bin_edges(b) is not None]
    return sorted(bins, key=lambda b: _bin_edges(b)[0])


def _scope_note(restricted: bool) -> str:
    return "moving objects" if restricted else "all objects (no motion state in the ground truth)"


# ---------------------------------------------------------------------------------------------- claims


def _fp_ordering(index: _MethodIndex, key: str, reading: str) -> Claim:
    strict = reading == "strict"
    claim_id = "table1_fp_order_strict" if strict else "table1_fp_order"
    text = ("FP rate: proposed < Con3 < Con2 < Con1" +
            (" (strict one-to-one reading: every detection beyond one per object is an FP)" if strict
             else " (paper reading: fragments of a detected object are not FPs)"))
    measured: list[Measured] = []
    for name in PAPER_METHODS:
        found = index.detector(name)
        fp = (found[1].get("false_positives") if found else None) or {}
        value = _num(fp.get(key))
        if found is None or math.isnan(value):
            why = "not in this run" if found is None else "has no FP rate (no exhaustively annotated clip)"
            return Claim(claim_id, text, "[P] Table 1", "not_testable", f"{name} {why}", measured)
        measured.append(Measured(found[0], value, _num(fp.get(f"{key}_low")), _num(fp.get(f"{key}_high")), "%"))
    pairs = list(zip(measured, measured[1:], strict=False))
    if not all(_has_interval(m) for m in measured):
        return Claim(claim_id, text, "[P] Table 1", "not_testable", NO_INTERVAL, measured)
    failed = [f"{a.what} !< {b.what}" for a, b in pairs if not _separated_below(a, b)]
    if not failed:
        return Claim(claim_id, text, "[P] Table 1", "holds", "every step of the order separates", measured)
    return Claim(claim_id, text, "[P] Table 1", "does_not_hold",
                 "intervals do not separate: " + ", ".join(failed), measured)


def _detection_highest_per_bin(index: _MethodIndex) -> Claim:
    text = "proposed has the highest detection rate of the four methods in every distance bin"
    source = "[P] Sec. V-C, Fig. 19"
    found = {name: index.detector(name) for name in PAPER_METHODS}
    missing = [name for name, f in found.items() if f is None]
    if missing:
        return Claim("fig19_highest_detection", text, source, "not_testable", f"{', '.join(missing)} not in this run")
    proposed_label, proposed = found["proposed"]
    measured, failed, restricted = [], [], False
    for bin_name in _distance_bins(proposed):
        cell, restricted = _cell(proposed, "all", bin_name)
        mine = _measure(f"{proposed_label} {bin_name} m", cell)
        if mine is None:
            continue
        measured.append(mine)
        for name in PAPER_METHODS[1:]:
            label, method = found[name]
            other = _measure(f"{label} {bin_name} m", _cell(method, "all", bin_name)[0])
            if other is None:
                continue
            measured.append(other)
            if not _separated_below(other, mine):
                failed.append(f"{bin_name} m vs {label}")
    if not measured:
        return Claim("fig19_highest_detection", text, source, "not_testable", "no ground truth with a distance")
    scope = _scope_note(restricted)
    if not failed:
        return Claim("fig19_highest_detection", text, source, "holds",
                     f"proposed's interval lies above the others in every bin ({scope}, frame level)", measured)
    return Claim("fig19_highest_detection", text, source, "does_not_hold",
                 f"not separated above in {len(failed)} comparisons, e.g. {', '.join(failed[:3])} ({scope})", measured)


def _level_claim(claim_id: str, text: str, source: str, measured: Iterable[Measured], threshold: float,
                 scope: str) -> Claim:
    measured = list(measured)
    if not measured:
        return Claim(claim_id, text, source, "not_testable", "no ground truth in these bins and classes")
    with_interval = [m for m in measured if _has_interval(m)]
    below = [m.what for m in with_interval if m.high < threshold]
    unsure = [m.what for m in with_interval if m.low < threshold <= m.high]
    level = f"{100 * threshold:.0f} %"
    if below:
        return Claim(claim_id, text, source, "does_not_hold",
                     f"upper bound below {level} (RECON threshold) for {', '.join(below[:4])} ({scope})", measured)
    if len(with_interval) < len(measured):
        missing = [m.what for m in measured if not _has_interval(m)]
        return Claim(claim_id, text, source, "not_testable",
                     f"{NO_INTERVAL} for {', '.join(missing[:4])}", measured)
    if unsure:
        return Claim(claim_id, text, source, "not_testable",
                     f"inconclusive: interval straddles {level} for {', '.join(unsure[:4])} ({scope})", measured)
    return Claim(claim_id, text, source, "holds", f"every lower bound reaches {level} ({scope})", measured)


def _class_bins(method: Mapping[str, Any], label: str, classes: Iterable[str], keep) -> tuple[list[Measured], bool]:
    measured, restricted = [], False
    for cls in classes:
        for bin_name in _distance_bins(method, cls):
            if not keep(_bin_edges(bin_name)):
                continue
            cell, restricted = _cell(method, cls, bin_name)
            m = _measure(f"{label} {cls} {bin_name} m", cell)
            if m is not None:
                measured.append(m)
    return measured, restricted


def _classes(method: Mapping[str, Any]) -> list[str]:
    return [c for c in (method.get("detection_rate") or {}) if c != "all"]


def _very_high_within_25m(index: _MethodIndex) -> Claim:
    text = "every moving-object class has a very high detection rate within 25 m"
    source = "[P] Sec. V-B, Fig. 16"
    found = index.detector("proposed")
    if found is None:
        return Claim("fig16_very_high_25m", text, source, "not_testable", "proposed not in this run")
    label, method = found
    measured, restricted = _class_bins(method, label, _classes(method), lambda e: e[1] <= 25)
    return _level_claim("fig16_very_high_25m", text, source, measured, VERY_HIGH, _scope_note(restricted))


def _vehicles_to_30m(index: _MethodIndex) -> Claim:
    text = "vehicles keep a high detection rate at 25-30 m"
    source = "[P] Sec. V-B, Fig. 16"
    found = index.detector("proposed")
    if found is None:
        return Claim("fig16_vehicles_30m", text, source, "not_testable", "proposed not in this run")
    label, method = found
    measured, restricted = _class_bins(method, label, ["vehicle"], lambda e: e[0] >= 25 and e[1] <= 30)
    return _level_claim("fig16_vehicles_30m", text, source, measured, HIGH, _scope_note(restricted))


def _tolerance_claim(claim_id: str, text: str, source: str, measured: Measured | None, paper: float,
                     why_missing: str) -> Claim:
    if measured is None or math.isnan(measured.value):
        return Claim(claim_id, text, source, "not_testable", why_missing, [measured] if measured else [])
    limit = PAPER_FIGURE_TOLERANCE * paper
    shown = _fmt(limit, measured.unit)
    if measured.value <= limit:
        return Claim(claim_id, text, source, "holds", f"within {PAPER_FIGURE_TOLERANCE:g}x the paper's figure "
                     f"(<= {shown}, RECON tolerance; no interval)", [measured])
    return Claim(claim_id, text, source, "does_not_hold", f"above {PAPER_FIGURE_TOLERANCE:g}x the paper's figure "
                 f"({shown}, RECON tolerance)", [measured])


def _paper_tracker(index: _MethodIndex) -> tuple[str, Mapping[str, Any]] | None:
    return index.tracker_on("proposed", "paper_kalman")


def _tracker_figure(index: _MethodIndex, key: str, count_key: str, what: str, unit: str) -> Measured | None:
    """A ``tracking`` figure of proposed+paper_kalman as a measured value, None when the run has none."""
    found = _paper_tracker(index)
    tracking = (found[1].get("tracking") if found else None) or {}
    value = tracking.get(key)
    if found is None or value is None:
        return None
    return Measured(f"{found[0]} {what}", _num(value), unit=unit, n=tracking.get(count_key))


def _position_difference(index: _MethodIndex) -> Claim:
    text = "mean |p_pred - p_det| of the tracker is about 1.67 px"
    measured = _tracker_figure(index, "innovation_px", "innovation_pairs", "mean innovation", "px")
    return _tolerance_claim("secVB_position_difference", text, "[P] Sec. V-B, Figs. 17-18", measured, 1.67,
                            "proposed+paper_kalman has no tracking metrics in this run")


def _matching_error(index: _MethodIndex) -> Claim:
    text = "the matching error rate of detected and estimated positions is about 1.8 %"
    measured = _tracker_figure(index, "matching_error_rate", "associations", "matching error rate", "%")
    return _tolerance_claim("secVB_matching_error", text, "[P] Sec. V-B", measured, 0.018,
                            "proposed+paper_kalman has no tracking metrics with ground-truth ids in this run")


def _real_time(index: _MethodIndex, context: ClaimContext) -> Claim:
    text = "detection and tracking run in real time (time per frame below the frame interval)"
    source = "[P] Sec. V-B"
    found = _paper_tracker(index) or index.detector("proposed")
    if found is None:
        return Claim("secVB_real_time", text, source, "not_testable", "proposed not in this run",
                     timing=True)
    total = (((found[1].get("timing") or {}).get("stages") or {}).get("total") or {})
    median = total.get("median_ms")
    if median is None or context.frame_interval_ms is None:
        why = "no timing" if median is None else "the clips have different or unknown frame rates"
        return Claim("secVB_real_time", text, source, "not_testable", why, timing=True)
    measured = [Measured(f"{found[0]} median time per frame", float(median), unit="ms", n=total.get("frames")),
                Measured("frame interval", context.frame_interval_ms, unit="ms")]
    verdict: Verdict = "holds" if median < context.frame_interval_ms else "does_not_hold"
    relation = "below" if verdict == "holds" else "not below"
    return Claim("secVB_real_time", text, source, verdict,
                 f"median {median:.1f} ms {relation} the {context.frame_interval_ms:.1f} ms frame interval "
                 f"(this machine, one process; [P]: 28 ms on a 3.4 GHz i7 at 640x480)", measured, timing=True)


def _robust_to_light(index: _MethodIndex) -> Claim:
    text = "the GMM is robust to sharp light changes (no rise of false positives during them)"
    source = "[P] Sec. III-A"
    found = index.detector("proposed")
    lighting = (found[1].get("lighting") if found else None) or {}
    steady, event = lighting.get("steady") or {}, lighting.get("event") or {}
    if found is None:
        return Claim("secIIIA_light_changes", text, source, "not_testable", "proposed not in this run")
    if not event.get("frames"):
        return Claim("secIIIA_light_changes", text, source, "not_testable",
                     "no frame of this run is inside a lighting event (configs/stress.yaml runs sunny_clouds)")
    a = Measured(f"{found[0]} FP rate, steady light", _num(steady.get("fp_rate")), _num(steady.get("fp_rate_low")),
                 _num(steady.get("fp_rate_high")), "%", n=steady.get("frames"))
    b = Measured(f"{found[0]} FP rate, lighting events", _num(event.get("fp_rate")), _num(event.get("fp_rate_low")),
                 _num(event.get("fp_rate_high")), "%", n=event.get("frames"))
    if not (_has_interval(a) and _has_interval(b)):
        return Claim("secIIIA_light_changes", text, source, "not_testable", NO_INTERVAL, [a, b])
    if b.low > a.high:
        return Claim("secIIIA_light_changes", text, source, "does_not_hold",
                     "the FP rate during lighting events is above the steady one (intervals separate)", [a, b])
    if b.high <= a.high + LIGHTING_MARGIN:
        return Claim("secIIIA_light_changes", text, source, "holds",
                     f"event FP rate at most {100 * LIGHTING_MARGIN:.0f} points above steady (RECON margin)", [a, b])
    return Claim("secIIIA_light_changes", text, source, "not_testable",
                 "inconclusive: the event interval is too wide to bound the rise", [a, b])


def _waiting_pedestrians(index: _MethodIndex) -> Claim:
    text = "background subtraction detects waiting pedestrians where frame subtraction does not"
    source = "[P] Sec. III-A"
    proposed, frames = index.detector("proposed"), index.detector(FRAME_SUBTRACTION)
    if proposed is None or frames is None:
        missing = "proposed" if proposed is None else FRAME_SUBTRACTION
        return Claim("secIIIA_waiting_pedestrians", text, source, "not_testable", f"{missing} not in this run")
    if not proposed[1].get("motion_detection_rate"):
        return Claim("secIIIA_waiting_pedestrians", text, source, "not_testable",
                     "the ground truth has no motion state (waiting objects unknown)")
    mine = _measure(f"{proposed[0]} waiting pedestrians", _cell(proposed[1], "pedestrian", "all", "waiting")[0])
    theirs = _measure(f"{frames[0]} waiting pedestrians", _cell(frames[1], "pedestrian", "all", "waiting")[0])
    if mine is None or theirs is None:
        return Claim("secIIIA_waiting_pedestrians", text, source, "not_testable", "no waiting pedestrian annotated")
    if _separated_below(theirs, mine):
        return Claim("secIIIA_waiting_pedestrians", text, source, "holds",
                     "background subtraction's interval lies above frame subtraction's", [mine, theirs])
    return Claim("secIIIA_waiting_pedestrians", text, source, "does_not_hold",
                 "background subtraction's interval does not lie above frame subtraction's", [mine, theirs])
