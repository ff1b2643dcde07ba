"""Known answers for the four verdicts of [P]'s claims, on hand-made typed evaluations (omnibench.paper)."""

from __future__ import annotations

import math

import pytest

from omnibench.evaluation.claims import Claim
from omnibench.evaluation.detection_rate import DetectionRateCell, RateCI
from omnibench.evaluation.families.false_positives import FalsePositiveSummary
from omnibench.evaluation.families.timing import TimingSummary
from omnibench.evaluation.families.tracking import TrackingSummary
from omnibench.evaluation.results import MethodEvaluation, RunEvaluation
from omnibench.evaluation.settings import EvaluationSettings
from omnibench.evaluation.timing import StageTiming
from omnibench.paper import MethodRoles, decide, reading
from omnibench.paper.claims import CLAIMS, ClaimSpec
from omnibench.paper.engine import with_readings
from omnibench.paper.rules import Ordering

SETTINGS = EvaluationSettings(bootstrap=200, confidence=0.95, seed=0)


def rate(value, low, high, total=100):
    return RateCI(value, low, high, round(value * total), total, units=total)


def cell(value, low, high, obj=None):
    """A cell whose frame level is ``(value, low, high)`` and object level ``obj`` (the same by default)."""
    obj = obj or (value, low, high)
    return DetectionRateCell(frame=rate(value, low, high, 500), object=rate(*obj, total=60))


def fp(value, low, high, strict=(math.nan, math.nan, math.nan)):
    return FalsePositiveSummary(tp=900, fp=100, ignored=0, frames=1000, minutes=1.6, fp_rate=value, fp_per_frame=0.1,
                                fp_per_minute=60.0, fp_rate_low=low, fp_rate_high=high, fp_rate_one_to_one=strict[0],
                                fp_rate_one_to_one_low=strict[1], fp_rate_one_to_one_high=strict[2],
                                fp_rate_units=200)


def motion(within30=(0.9, 0.85, 0.95), within25=None, waiting=(0.8, 0.7, 0.9), vehicle30=(0.9, 0.85, 0.95)):
    within25 = within25 or {"vehicle": (0.97, 0.93, 0.99), "pedestrian": (0.95, 0.91, 0.98)}
    return {
        "moving": {"all": {"0-5": cell(*within30), "25-30": cell(*within30)}, "vehicle": {"25-30": cell(*vehicle30)}},
        "moving within 25 m": {cls: {"all": cell(*v)} for cls, v in within25.items()},
        "moving within 30 m": {"all": {"all": cell(*within30)}},
        "waiting": {"pedestrian": {"all": cell(*waiting)}},
    }


def detector(label, fp_rate, **motion_args):
    rates = {"all": {}, "vehicle": {}, "pedestrian": {}}
    return MethodEvaluation(label, label, None, ["a"], {
        "false_positives": fp_rate, "detection_rate": rates, "motion_detection_rate": motion(**motion_args)})


def tracker(innovation=2.0, errors=(2, 100)):
    summary = TrackingSummary(innovation_px=innovation, innovation_pairs=100, matching_error_rate=errors[0] / errors[1],
                              wrong_associations=errors[0], associations=errors[1], position_error_px=1.0,
                              position_error_m=0.1, position_pairs=10, position_pairs_m=10, clear={}, hota={})
    return MethodEvaluation("proposed+paper_kalman", "proposed", "paper_kalman", ["a"], {"tracking": summary})


def timed(label, median_ms):
    timing = TimingSummary(stages={"total": StageTiming(median_ms, median_ms, median_ms, 500)}, image_sizes=[],
                           cpu="test", warmup_frames=0)
    return timing


def run(**methods) -> RunEvaluation:
    base = {
        "proposed": detector("proposed", fp(0.05, 0.04, 0.06, strict=(0.2, 0.18, 0.22))),
        "con3": detector("con3", fp(0.08, 0.07, 0.09, strict=(0.15, 0.13, 0.17)), within30=(0.6, 0.5, 0.7)),
        "con2": detector("con2", fp(0.11, 0.10, 0.12), within30=(0.55, 0.45, 0.65)),
        "con1": detector("con1", fp(0.14, 0.13, 0.15), within30=(0.5, 0.4, 0.6)),
        "frame_difference": detector("frame_difference", fp(0.3, 0.2, 0.4), waiting=(0.1, 0.05, 0.2)),
        "proposed+paper_kalman": tracker(),
    }
    base.update(methods)
    return RunEvaluation(methods={k: v for k, v in base.items() if v is not None}, settings=SETTINGS)


def by_id(evaluation, **kw) -> dict[str, Claim]:
    return {c.id: c for c in decide(evaluation, **kw)}


def test_every_declared_claim_is_decided_once_in_order():
    claims = decide(run())
    assert [c.id for c in claims] == [s.id for s in CLAIMS]
    assert len({s.id for s in CLAIMS}) == len(CLAIMS)
    assert all(c.verdict in ("holds", "does_not_hold", "inconclusive", "not_testable") for c in claims)


def test_separated_orders_hold_and_the_reason_names_values_in_order():
    claims = by_id(run())
    assert claims["table1_fp_below_conventional"].verdict == "holds"
    order = claims["table1_fp_order"]
    assert order.verdict == "holds"
    assert "proposed 5.0 % < con3 8.0 %: the intervals separate in the claimed order" in order.reason
    assert claims["fig19_highest_detection"].verdict == "holds"
    assert claims["secIIIA_waiting_pedestrians"].verdict == "holds"


def test_overlapping_intervals_are_inconclusive_not_refuted():
    claims = by_id(run(con3=detector("con3", fp(0.055, 0.045, 0.07))))
    order = claims["table1_fp_order"]
    assert order.verdict == "inconclusive"
    assert order.reason == "proposed 5.0 % < con3 5.5 %: the intervals overlap ([4.0 %, 6.0 %] and [4.5 %, 7.0 %])"
    assert claims["table1_fp_below_conventional"].verdict == "inconclusive"


def test_reversed_separated_intervals_do_not_hold_and_say_so():
    # con2 well above con1: [P]'s order con2 < con1 reversed with separated intervals
    claims = by_id(run(con2=detector("con2", fp(0.437, 0.423, 0.452))))
    order = claims["table1_fp_order"]
    assert order.verdict == "does_not_hold"
    assert "con2 43.7 % > con1 14.0 %: the intervals separate in the reverse order" in order.reason
    # the sentence of [P] (proposed below each conventional method) still holds
    assert claims["table1_fp_below_conventional"].verdict == "holds"


def test_a_missing_method_or_quantity_is_not_testable():
    claims = by_id(run(con2=None))
    assert claims["table1_fp_order"].verdict == "not_testable"
    assert claims["table1_fp_order"].reason == "con2 not in this run"
    no_fp = by_id(run(con1=detector("con1", None)))
    assert no_fp["table1_fp_order"].verdict == "not_testable"
    assert "no false-positive rate" in no_fp["table1_fp_order"].reason
    assert by_id(run(**{"proposed+paper_kalman": None}))["secVB_position_difference"].verdict == "not_testable"
    assert by_id(run())["secIIIA_light_changes"].verdict == "not_testable"


def test_levels_hold_fail_or_stay_inconclusive_by_the_interval():
    claims = by_id(run())
    assert claims["fig16_very_high_25m"].verdict == "holds"     # lower bounds 93 % and 91 % reach 90 %
    assert claims["fig16_vehicles_30m"].verdict == "holds"      # 85 % >= 80 %
    low = detector("proposed", fp(0.05, 0.04, 0.06), within25={"vehicle": (0.95, 0.85, 0.99)},
                   vehicle30=(0.5, 0.4, 0.6))
    claims = by_id(run(proposed=low))
    assert claims["fig16_very_high_25m"].verdict == "inconclusive"
    assert "straddles 90.0 %" in claims["fig16_very_high_25m"].reason
    assert claims["fig16_vehicles_30m"].verdict == "does_not_hold"
    assert "upper bound stays below 80.0 %" in claims["fig16_vehicles_30m"].reason


def test_detection_claims_are_decided_on_objects_with_frames_beside_them_and_the_level_reading_switches():
    # objects straddle 90 %, frames clear it: object level decides by default, frame level under its reading
    split = detector("proposed", fp(0.05, 0.04, 0.06), within25={"vehicle": (0.95, 0.92, 0.97)})
    split.sections["motion_detection_rate"]["moving within 25 m"]["vehicle"]["all"] = DetectionRateCell(
        frame=rate(0.95, 0.92, 0.97, 500), object=rate(0.9, 0.8, 0.97, 30))
    evaluation = run(proposed=split)
    claim = by_id(evaluation)["fig16_very_high_25m"]
    assert claim.verdict == "inconclusive"
    assert [m.role for m in claim.measured] == ["decides", "detail"]
    assert "(objects)" in claim.measured[0].what and "(frames)" in claim.measured[1].what
    assert by_id(evaluation, reading=reading("frame_level"))["fig16_very_high_25m"].verdict == "holds"


def test_fp_reading_switches_table1_to_the_one_to_one_rate():
    claims = by_id(run(), reading=reading("fp_one_to_one"))
    assert claims["table1_fp_order"].verdict == "does_not_hold"  # proposed's strict 20 % above con3's 15 %
    assert "proposed 20.0 % > con3 15.0 %" in claims["table1_fp_order"].reason


def test_tolerance_claims_without_clip_intervals_are_inconclusive_and_with_them_decide():
    claims = by_id(run())
    assert claims["secVB_position_difference"].verdict == "inconclusive"  # one run-level figure, no clips
    assert "has no interval" in claims["secVB_position_difference"].reason
    per_clip = {f"c{i}": {"proposed+paper_kalman": tracker(innovation=2.0 + 0.1 * i, errors=(10 + i, 100))}
                for i in range(6)}
    evaluation = RunEvaluation(methods=run().methods, settings=SETTINGS, by_clip=per_clip)
    claims = by_id(evaluation)
    assert claims["secVB_position_difference"].verdict == "holds"   # 2.0-2.5 px, all within 3.34 px
    assert claims["secVB_matching_error"].verdict == "does_not_hold"  # 10-15 % against 3.6 %
    assert "the lower bound is beyond 3.6 %" in claims["secVB_matching_error"].reason


def test_real_time_against_papers_budget_and_the_load_it_was_measured_under():
    fast = run(proposed=detector("proposed", fp(0.05, 0.04, 0.06)))
    fast.methods["proposed"].sections["timing"] = timed("proposed", 20.0)
    assert by_id(fast)["secVB_real_time"].verdict == "holds"
    slow = run()
    slow.methods["proposed"].sections["timing"] = timed("proposed", 55.0)
    assert by_id(slow, load_average=0.5, cpus=2)["secVB_real_time"].verdict == "does_not_hold"
    busy = by_id(slow, load_average=3.5, cpus=2)["secVB_real_time"]
    assert busy.verdict == "inconclusive"
    assert "under load" in busy.reason and "load average 3.5 on 2 CPUs" in busy.reason


def test_roles_bind_papers_methods_to_other_labels():
    methods = dict(run().methods)
    mine = methods.pop("proposed")
    methods["mine"] = MethodEvaluation("mine", "mine", None, ["a"], mine.sections)
    evaluation = RunEvaluation(methods=methods, settings=SETTINGS)
    assert by_id(evaluation)["table1_fp_order"].verdict == "not_testable"
    assert by_id(evaluation, roles=MethodRoles(proposed="mine"))["table1_fp_order"].verdict == "holds"


def test_readings_are_recorded_and_counted_per_claim():
    evaluation = run()
    claims = decide(evaluation)
    merged = with_readings(claims, {"default": claims,
                                    "fp_one_to_one": decide(evaluation, reading=reading("fp_one_to_one"))})
    order = {c.id: c for c in merged}["table1_fp_order"]
    assert order.readings == {"default": "holds", "fp_one_to_one": "does_not_hold"}
    assert order.robustness_text() == "holds in 1 of 2 readings"


def test_claims_round_trip_through_json():
    for claim in with_readings(decide(run()), {"default": decide(run())}):
        back = Claim.from_dict(claim.to_dict())
        assert back.id == claim.id and back.verdict == claim.verdict and back.readings == claim.readings


@pytest.mark.parametrize("spec", CLAIMS, ids=lambda s: s.id)
def test_every_claim_cites_papers_section(spec):
    assert spec.source.startswith("[P] ")


def test_a_claim_is_one_spec_entry_decided_by_the_engine_and_shown_in_the_report():
    """The recipe of CONTRIBUTING.md: a new claim is one ClaimSpec (here: Con3 below Con1 in Table 1) and this test."""
    from omnibench.reporting.claims_table import claims_frame

    spec = ClaimSpec("table1_con3_below_con1", "Con3 has fewer false positives than Con1", "[P] Table 1",
                     Ordering(("con3", "con1"), "below", "first"))
    claims = decide(run(), specs=(*CLAIMS, spec))
    assert [c.id for c in claims] == [*(s.id for s in CLAIMS), spec.id]
    added = claims[-1]
    assert added.verdict == "holds" and "con3 8.0 % < con1 14.0 %" in added.reason
    reversed_run = run(con3=detector("con3", fp(0.30, 0.28, 0.32)))
    assert decide(reversed_run, specs=(spec,))[0].verdict == "does_not_hold"
    shown = claims_frame(claims)
    assert shown["verdict"].iloc[-1] == "holds" and "Con3 has fewer false positives" in shown["claim"].iloc[-1]
