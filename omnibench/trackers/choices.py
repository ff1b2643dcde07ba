"""The named choices of the trackers' parameters, as ``Literal`` types in a module that imports nothing.

:mod:`omnibench.trackers.direction` and :mod:`omnibench.trackers.paper_kalman` use them
(and offer them under the same names); the command line names them without importing
a tracker.
"""

from __future__ import annotations

from typing import Literal

#: Rule for several candidates in a track's search region (:func:`omnibench.trackers.direction.choose_candidate`).
CandidateRule = Literal["paper_direction", "direction_veto"]
#: Update mode of ``paper_kalman``.
Mode = Literal["paper", "kalman"]
#: Assignment of detections to tracks: greedy (oldest track first) or global (Hungarian).
Assignment = Literal["greedy", "global"]
#: Shape of ``paper_kalman``'s search region.
GateShape = Literal["rectangle", "ellipse"]
