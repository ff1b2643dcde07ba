"""The explanations written into ``metrics.json`` when a metric is skipped or has a caveat (``docs/metrics.md``)."""

from omnibench.evaluation.units import BLOCK_SECONDS

NOT_EXHAUSTIVE = ("annotation is not exhaustive (not every mover is labelled), so unmatched detections "
                  "cannot be called false positives")
NO_OBJECTS = ("ground truth has no track identities (every box is its own object), so object-level rates are "
              "undefined; frame-level intervals resample blocks of consecutive frames")
FRAME_BLOCK_UNITS = (f"on clips without track ids the intervals resample {BLOCK_SECONDS:g} s blocks of consecutive frames instead of "
                     "objects, and object-level rates count only clips with track ids")
IDENTITY_METRICS = ("ground truth has no track identities: the matching error rate, CLEAR-MOT (MOTA, MOTP, IDF1, "
                    "IDSW) and HOTA (DetA, AssA) are not computed; the mean |p_pred - p_det| and the position errors "
                    "need no identities and are reported")
TRACKING_NOT_EXHAUSTIVE = ("annotation is not exhaustive: CLEAR-MOT, IDF1 and HOTA score only tracks that overlap an "
                           "annotated object or ignore region (tracking_scope: annotated_only); tracks elsewhere may "
                           "follow unlabelled movers and are left out")
NO_EXHAUSTIVE_CLIP = "no exhaustively annotated clip"
NO_FRAME_SCORED = "no frame is scored"
NO_DETECTIONS_SCORED = "no detection in the scored frames"
TRACKING_ALL_CLASSES = ("tracking: CLEAR-MOT, IDF1, HOTA and the paper's tracking figures pool all classes; "
                        "per-class values are not computed because tracks carry no class")
