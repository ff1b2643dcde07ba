"""Trackers: importing this package registers every built-in tracker.

``paper_kalman`` ([P] Sec. IV, spec §5), ``sort`` (a SORT-style baseline) and
``s3_multi`` ([S3] Sec. 5.4) all keep their state in unwrapped x and compare positions
across the ERP seam (spec §5.2).
"""

from omnibench import registry
from omnibench.trackers.paper_kalman import PaperKalmanTracker

registry.trackers.register("paper_kalman")(PaperKalmanTracker)

__all__ = ["PaperKalmanTracker"]
