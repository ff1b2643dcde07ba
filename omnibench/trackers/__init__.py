"""Trackers: ``paper_kalman`` ([P] Sec. IV), ``sort`` (a SORT-style baseline), ``s3_multi`` ([S3] Sec. 5.4).

All keep their state in unwrapped x and compare positions across the ERP seam
(``docs/reconstructions.md#erp-seam``). Each registers itself with ``@registry.trackers.register``; the registry imports
every module of this package, so there is no import list.
"""

from typing import TYPE_CHECKING

from omnibench._lazy import attach

if TYPE_CHECKING:  # the names attach() offers, for the type checker (tests/foundation/test_lazy_faces.py)
    from omnibench.trackers.base import Tracker as Tracker
    from omnibench.trackers.base import TrackListTracker as TrackListTracker
    from omnibench.trackers.base import TrackState as TrackState
else:
    __all__, __getattr__, __dir__ = attach(__name__, base="Tracker TrackListTracker TrackState")
