"""The claims of [P], declared: each its id, [P]'s sentence and section, and the rule that decides it.

Adding a claim is one entry of :data:`CLAIMS` (and its test); the engine
(:mod:`omnibench.paper.engine`) decides them in this order, the order of [P]'s text. The thresholds
that turn [P]'s words into numbers are RECON and named here once (``docs/robustness.md``):

* "very high" detection ([P] Sec. V-B, Fig. 16): a rate of at least :data:`VERY_HIGH`;
* "high" detection of vehicles at 30 m ([P] Sec. V-B): at least :data:`HIGH`;
* a figure [P] gives without an interval (1.67 px, 1.8 %) is reproduced when the measured value is at
  most :data:`PAPER_FIGURE_TOLERANCE` times the paper's (pixel figures also depend on the image size,
  which differs from [P]'s 640x480);
* "robust to sharp light changes" ([P] Sec. III-A): the FP rate during lighting events at most
  :data:`LIGHTING_MARGIN` above the steady-light one.
"""

from __future__ import annotations

from dataclasses import dataclass

from omnibench.paper.rules import NoRiseInLight, Ordering, Population, Reaches, RealTime, Rule, Tolerance

#: "very high detection rates" ([P] Sec. V-B, Fig. 16), RECON.
VERY_HIGH = 0.90
#: "high detection rates" of vehicles at 25-30 m ([P] Sec. V-B), RECON.
HIGH = 0.80
#: A figure [P] states without an interval is reproduced within this factor (RECON).
PAPER_FIGURE_TOLERANCE = 2.0
#: Largest rise of the FP rate during lighting events that is "robust" (RECON).
LIGHTING_MARGIN = 0.05
#: [P]'s time per frame (Sec. V-B: 28 ms on a 3.4 GHz Core i7 at 640x480).
PAPER_FRAME_MS = 28.0
#: The budget of online processing at 25 fps ([P] Sec. V-B: "below 25 fps"), ms.
REAL_TIME_BUDGET_MS = 40.0


@dataclass(frozen=True, slots=True)
class ClaimSpec:
    """One claim of [P]: its id, [P]'s sentence, where [P] makes it, and its rule.

    ``timing`` marks a claim decided by measured time (machine-dependent).
    """

    id: str
    sentence: str
    source: str
    rule: Rule
    timing: bool = False


#: Every claim of [P] that a run can test, in the order of [P]'s text.
CLAIMS: tuple[ClaimSpec, ...] = (
    ClaimSpec("table1_fp_below_conventional",
              "the proposed method has fewer false positives than the conventional methods Con1-Con3",
              "[P] Table 1, Sec. V-C",
              Ordering(("proposed", "con1", "con2", "con3"), "below", "first")),
    ClaimSpec("table1_fp_order", "false-positive rate: proposed < Con3 < Con2 < Con1", "[P] Table 1",
              Ordering(("proposed", "con3", "con2", "con1"), "below", "chain")),
    ClaimSpec("fig19_highest_detection",
              "the proposed method detects moving objects more often than Con1-Con3 (to 30 m)",
              "[P] Sec. V-C, Fig. 19",
              Ordering(("proposed", "con1", "con2", "con3"), "above", "first",
                       quantity=Population("moving within 30 m"), detail_bins=True)),
    ClaimSpec("fig16_very_high_25m", "every moving-object class has a very high detection rate within 25 m",
              "[P] Sec. V-B, Fig. 16",
              Reaches("proposed", Population("moving within 25 m"), VERY_HIGH,
                      f"RECON threshold {100 * VERY_HIGH:.0f} %")),
    ClaimSpec("fig16_vehicles_30m", "vehicles keep a high detection rate at 25-30 m", "[P] Sec. V-B, Fig. 16",
              Reaches("proposed", Population("moving", "vehicle", "25-30"), HIGH,
                      f"RECON threshold {100 * HIGH:.0f} %", classes="one")),
    ClaimSpec("secVB_position_difference", "the mean |p_pred - p_det| of the tracker is about 1.67 px",
              "[P] Sec. V-B, Figs. 17-18", Tolerance("innovation", 1.67, PAPER_FIGURE_TOLERANCE)),
    ClaimSpec("secVB_matching_error", "the matching error rate of detected and estimated positions is about 1.8 %",
              "[P] Sec. V-B", Tolerance("matching_error", 0.018, PAPER_FIGURE_TOLERANCE)),
    ClaimSpec("secVB_real_time", "detection runs online: 28 ms per frame, below the 40 ms of 25 fps",
              "[P] Sec. V-B", RealTime(REAL_TIME_BUDGET_MS, PAPER_FRAME_MS), timing=True),
    ClaimSpec("secIIIA_light_changes",
              "the GMM is robust to sharp light changes (no rise of false positives during them)",
              "[P] Sec. III-A", NoRiseInLight(LIGHTING_MARGIN)),
    ClaimSpec("secIIIA_waiting_pedestrians",
              "background subtraction detects waiting pedestrians where frame subtraction does not",
              "[P] Sec. III-A",
              Ordering(("proposed", "frame_subtraction"), "above", "first",
                       quantity=Population("waiting", "pedestrian"))),
)
