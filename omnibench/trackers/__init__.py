"""Trackers: ``paper_kalman`` ([P] Sec. IV, spec §5), ``sort`` (a SORT-style baseline), ``s3_multi`` ([S3] Sec. 5.4).

All keep their state in unwrapped x and compare positions across the ERP seam (spec
§5.2). Each registers itself with ``@registry.trackers.register``; the registry imports
every module of this package, so there is no import list.
"""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(__name__, base="Tracker TrackListTracker TrackState")
