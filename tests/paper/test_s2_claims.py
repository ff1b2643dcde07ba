"""Known answers of [S2]'s claims: each verdict a claim can reach, on hand-made counts."""

from __future__ import annotations

from omnibench.paper.s2 import ClassifierCounts, ClipCount, S2View, decide_s2


def _cells(still: int, moving: int, moving_with: int, total: int = 200) -> dict:
    def clips(success: int) -> list[ClipCount]:
        return [ClipCount("a", success // 2, total // 2), ClipCount("b", success - success // 2, total // 2)]

    return {("still", False): clips(still), ("moving", False): clips(moving), ("still", True): clips(still),
            ("moving", True): clips(moving_with)}


def _verdicts(view: S2View) -> dict[str, str]:
    return {c.id: c.verdict for c in decide_s2(view)}


def test_each_verdict_of_the_classifier_accuracy_claim() -> None:
    def verdict(kept: int, dropped: int, n: int = 2000) -> str:
        counts = ClassifierCounts("svm", kept, n, dropped, n)
        return _verdicts(S2View(counts, {}, resamples=500))["s2_classifier_accuracy"]

    assert verdict(1760, 1800) == "holds"            # 89 %
    assert verdict(1000, 1100) == "does_not_hold"    # 52.5 %, far below 78.9 %
    assert verdict(16, 15, n=20) == "inconclusive"   # 77.5 % of 40 detections: the interval straddles 78.9 %
    assert _verdicts(S2View(None))["s2_classifier_accuracy"] == "not_testable"
    assert _verdicts(S2View(ClassifierCounts("svm", 3, 3, 0, 0)))["s2_classifier_accuracy"] == "not_testable"


def test_each_verdict_of_the_tracking_claims() -> None:
    held = _verdicts(S2View(None, _cells(190, 120, 170), resamples=500))
    assert held["s2_tracking_falls_moving"] == "holds" and held["s2_classifier_improves_moving"] == "holds"
    reversed_ = _verdicts(S2View(None, _cells(100, 180, 120), resamples=500))
    assert reversed_["s2_tracking_falls_moving"] == "does_not_hold"
    assert reversed_["s2_classifier_improves_moving"] == "does_not_hold"
    close = _verdicts(S2View(None, _cells(150, 148, 151), resamples=500))
    assert close["s2_tracking_falls_moving"] == "inconclusive" and close["s2_classifier_improves_moving"] == "inconclusive"
    missing = _cells(150, 140, 150)
    del missing[("moving", True)]
    gone = _verdicts(S2View(None, missing))
    assert gone["s2_classifier_improves_moving"] == "not_testable" and gone["s2_tracking_falls_moving"] != "not_testable"


def test_claims_cite_s2_and_carry_their_values() -> None:
    claims = decide_s2(S2View(ClassifierCounts("svm", 90, 100, 85, 100), _cells(190, 120, 170), resamples=200))
    assert [c.source.startswith("[S2] Sec. IV") for c in claims] == [True, True, True]
    first = claims[0]
    assert first.measured[0].value == (0.9 + 0.85) / 2 and first.measured[0].has_interval
