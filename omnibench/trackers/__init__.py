"""Trackers: importing this package registers every built-in tracker.

``paper_kalman`` ([P] Sec. IV, spec §5), ``sort`` (a SORT-style baseline) and
``s3_multi`` ([S3] Sec. 5.4) all keep their state in unwrapped x and compare positions
across the ERP seam (spec §5.2).
"""

from omnibench import registry
from omnibench.trackers.paper_kalman import PaperKalmanTracker
from omnibench.trackers.s3_multi import S3MultiTracker
from omnibench.trackers.sort import SortTracker

registry.trackers.register("paper_kalman")(PaperKalmanTracker)
registry.trackers.register("sort")(SortTracker)
registry.trackers.register("s3_multi")(S3MultiTracker)

__all__ = ["PaperKalmanTracker", "S3MultiTracker", "SortTracker"]
