"""The explanations written into ``metrics.json`` when a metric is skipped or has a caveat (``docs/metrics.md``)."""

NOT_EXHAUSTIVE = ("annotation is not exhaustive (not every mover is labelled), so unmatched detections "
                  "cannot be called false positives")
NO_IDENTITIES = "ground truth has no track identities, so tracking metrics are undefined"
TRACKING_NOT_EXHAUSTIVE = ("annotation is not exhaustive: CLEAR-MOT, IDF1 and HOTA score only tracks that overlap an "
                           "annotated object or ignore region (tracking_scope: annotated_only); tracks elsewhere may "
                           "follow unlabelled movers and are left out")
TRACKING_ALL_CLASSES = ("tracking: CLEAR-MOT, IDF1, HOTA and the paper's tracking figures pool all classes; "
                        "per-class values are not computed because tracks carry no class")
