"""Known answers for the verdict rules of the claims table ([P] Secs. III-A, V; omnibench.evaluation.claims)."""

from __future__ import annotations

import math

import pytest

from omnibench.evaluation.claims import Claim, ClaimContext, evaluate_claims


def cell(rate, low, high, total=100):
    return {"frame": {"rate": rate, "low": low, "high": high, "hits": round(rate * total), "total": total}}


def detector(name, fp=(0.1, 0.08, 0.12), strict=None, rates=None, motion=None, lighting=None):
    rates = rates or {"all": {"0-5": cell(0.95, 0.92, 0.98), "20-25": cell(0.93, 0.91, 0.96)},
                      "vehicle": {"0-5": cell(0.97, 0.95, 0.99), "25-30": cell(0.9, 0.85, 0.95)}}
    method = {"detector": name, "tracker": None, "detection_rate": rates,
              "false_positives": {"fp_rate": fp[0], "fp_rate_low": fp[1], "fp_rate_high": fp[2]}}
    if strict is not None:
        method["false_positives"].update(fp_rate_one_to_one=strict[0], fp_rate_one_to_one_low=strict[1],
                                         fp_rate_one_to_one_high=strict[2])
    if motion is not None:
        method["motion_detection_rate"] = motion
    if lighting is not None:
        method["lighting"] = lighting
    return method


def paper_run(**overrides):
    methods = {
        "proposed": detector("proposed", fp=(0.05, 0.04, 0.06), strict=(0.2, 0.18, 0.22)),
        "con3": detector("con3", fp=(0.08, 0.07, 0.09), strict=(0.15, 0.13, 0.17),
                         rates={"all": {"0-5": cell(0.8, 0.75, 0.85), "20-25": cell(0.7, 0.6, 0.8)}}),
        "con2": detector("con2", fp=(0.11, 0.10, 0.12), strict=(0.3, 0.28, 0.32),
                         rates={"all": {"0-5": cell(0.7, 0.65, 0.75), "20-25": cell(0.6, 0.5, 0.7)}}),
        "con1": detector("con1", fp=(0.14, 0.13, 0.15), strict=(0.4, 0.38, 0.42),
                         rates={"all": {"0-5": cell(0.6, 0.55, 0.65), "20-25": cell(0.5, 0.4, 0.6)}}),
        "proposed+paper_kalman": {"detector": "proposed", "tracker": "paper_kalman",
                                  "tracking": {"innovation_px": 2.0, "innovation_pairs": 50,
                                               "matching_error_rate": 0.05, "associations": 40},
                                  "timing": {"stages": {"total": {"median_ms": 20.0, "frames": 100}}}},
    }
    methods.update(overrides)
    return methods


def by_id(methods, context=None):
    return {c.id: c for c in evaluate_claims(methods, context or ClaimContext(frame_interval_ms=1000 / 30))}


def test_fp_order_holds_when_every_step_separates_and_the_strict_reading_can_disagree():
    claims = by_id(paper_run())
    assert claims["table1_fp_order"].verdict == "holds"
    strict = claims["table1_fp_order_strict"]
    assert strict.verdict == "does_not_hold"  # proposed's strict 20 % is above con3's 15 %
    assert "proposed !< con3" in strict.reason
    assert "the paper reading holds, the strict one-to-one reading does_not_hold" in claims["table1_fp_order"].reason


def test_fp_order_with_overlapping_intervals_does_not_hold():
    run = paper_run(con3=detector("con3", fp=(0.055, 0.045, 0.07)))
    claim = by_id(run)["table1_fp_order"]
    assert claim.verdict == "does_not_hold"
    assert claim.reason == "intervals do not separate: proposed !< con3"


def test_fp_order_without_a_method_is_not_testable():
    run = paper_run()
    del run["con2"]
    claims = by_id(run)
    assert claims["table1_fp_order"].verdict == "not_testable"
    assert claims["table1_fp_order"].reason == "con2 not in this run"
    assert claims["fig19_highest_detection"].verdict == "not_testable"


def test_highest_detection_per_bin_needs_separation_in_every_bin():
    assert by_id(paper_run())["fig19_highest_detection"].verdict == "holds"
    close = detector("con3", rates={"all": {"0-5": cell(0.9, 0.85, 0.93), "20-25": cell(0.7, 0.6, 0.8)}})
    claim = by_id(paper_run(con3=close))["fig19_highest_detection"]
    assert claim.verdict == "does_not_hold"
    assert "0-5 m vs con3" in claim.reason


def test_levels_hold_fail_or_stay_inconclusive_by_the_interval():
    claims = by_id(paper_run())
    assert claims["fig16_very_high_25m"].verdict == "holds"   # all lower bounds >= 90 %
    assert claims["fig16_vehicles_30m"].verdict == "holds"    # 85 % >= 80 %
    low = detector("proposed", fp=(0.05, 0.04, 0.06),
                   rates={"vehicle": {"0-5": cell(0.95, 0.85, 0.99), "25-30": cell(0.5, 0.4, 0.6)}})
    claims = by_id(paper_run(proposed=low))
    assert claims["fig16_very_high_25m"].verdict == "not_testable"  # 85-99 straddles 90
    assert "straddles 90 %" in claims["fig16_very_high_25m"].reason
    assert claims["fig16_vehicles_30m"].verdict == "does_not_hold"  # upper 60 % < 80 %


def test_motion_state_is_used_when_present_and_named_when_absent():
    moving = {"moving": {"all": {"0-5": cell(0.99, 0.98, 1.0)}, "vehicle": {"0-5": cell(0.99, 0.98, 1.0)}}}
    claims = by_id(paper_run(proposed=detector("proposed", fp=(0.05, 0.04, 0.06), motion=moving)))
    assert "(moving objects)" in claims["fig16_very_high_25m"].reason
    assert "no motion state" in by_id(paper_run())["fig16_very_high_25m"].reason


def test_tolerance_claims_compare_with_twice_the_papers_figure():
    claims = by_id(paper_run())
    assert claims["secVB_position_difference"].verdict == "holds"      # 2.0 <= 3.34 px
    assert claims["secVB_matching_error"].verdict == "does_not_hold"   # 5 % > 3.6 %
    assert claims["secVB_real_time"].verdict == "holds"                # 20 ms < 33.3 ms
    slow = by_id(paper_run(), ClaimContext(frame_interval_ms=10.0))["secVB_real_time"]
    assert slow.verdict == "does_not_hold"
    assert by_id(paper_run(), ClaimContext())["secVB_real_time"].verdict == "not_testable"


def test_light_changes_need_event_frames_and_are_decided_by_the_margin():
    assert by_id(paper_run())["secIIIA_light_changes"].verdict == "not_testable"

    def lit(event):
        steady = {"frames": 500, "fp_rate": 0.05, "fp_rate_low": 0.04, "fp_rate_high": 0.06}
        return paper_run(proposed=detector("proposed", fp=(0.05, 0.04, 0.06),
                                           lighting={"steady": steady, "event": event}))

    def event(rate, low, high):
        return {"frames": 60, "fp_rate": rate, "fp_rate_low": low, "fp_rate_high": high}

    assert by_id(lit(event(0.07, 0.05, 0.10)))["secIIIA_light_changes"].verdict == "holds"
    assert by_id(lit(event(0.30, 0.25, 0.35)))["secIIIA_light_changes"].verdict == "does_not_hold"
    assert by_id(lit(event(0.08, 0.03, 0.25)))["secIIIA_light_changes"].verdict == "not_testable"


def test_waiting_pedestrians_compare_background_with_frame_subtraction():
    def waiting(rate, low, high):
        return {"moving": {"all": {}}, "waiting": {"pedestrian": {"all": cell(rate, low, high)}}}

    run = paper_run(proposed=detector("proposed", fp=(0.05, 0.04, 0.06), motion=waiting(0.6, 0.5, 0.7)),
                    frame_difference=detector("frame_difference", motion=waiting(0.1, 0.05, 0.15)))
    assert by_id(run)["secIIIA_waiting_pedestrians"].verdict == "holds"
    run["frame_difference"] = detector("frame_difference", motion=waiting(0.55, 0.45, 0.65))
    assert by_id(run)["secIIIA_waiting_pedestrians"].verdict == "does_not_hold"
    del run["frame_difference"]
    assert by_id(run)["secIIIA_waiting_pedestrians"].verdict == "not_testable"


@pytest.mark.parametrize("claim", evaluate_claims(paper_run(), ClaimContext(33.3)), ids=lambda c: c.id)
def test_claims_round_trip_through_their_json_form(claim):
    data = claim.to_dict()
    assert set(data) == {"id", "claim", "source", "verdict", "reason", "measured", "timing"}
    assert data["verdict"] in ("holds", "does_not_hold", "not_testable")
    back = Claim.from_dict({**data, "measured": [{k: (None if isinstance(v, float) and math.isnan(v) else v)
                                                   for k, v in m.items()} for m in data["measured"]]})
    assert back.id == claim.id and back.verdict == claim.verdict and len(back.measured) == len(claim.measured)


def test_a_level_fails_on_a_bin_below_the_threshold_even_when_another_bin_has_no_interval():
    rates = {"vehicle": {"0-5": cell(0.5, 0.4, 0.6), "5-10": {"frame": {"rate": 1.0, "low": None, "high": None,
                                                                           "hits": 2, "total": 2}}}}
    claims = by_id(paper_run(proposed=detector("proposed", fp=(0.05, 0.04, 0.06), rates=rates)))
    assert claims["fig16_very_high_25m"].verdict == "does_not_hold"
    rates["vehicle"]["0-5"] = cell(0.97, 0.95, 0.99)
    claims = by_id(paper_run(proposed=detector("proposed", fp=(0.05, 0.04, 0.06), rates=rates)))
    assert claims["fig16_very_high_25m"].verdict == "not_testable"
    assert "proposed vehicle 5-10 m" in claims["fig16_very_high_25m"].reason
