"""The named choices of the evaluation, as ``Literal`` types in a module that imports nothing.

:mod:`omnibench.evaluation.params` uses them (and offers them under the same names); the
command line names them without importing pydantic.
"""

from __future__ import annotations

from typing import Literal

#: Matching rules of ground truth to detections and tracks.
MatchingName = Literal["centre_in_box", "centre_distance", "iou", "box_overlap"]

#: The matching rule of a config without ``evaluation.matching`` and of ``omnibench evaluate`` without ``--matching``
#: (one default for both: ``docs/metrics.md``).
DEFAULT_MATCHING: MatchingName = "centre_in_box"
