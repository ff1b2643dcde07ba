"""A third-party-style component, loaded in the tests through the entry-point path."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field


class DummyDetector:
    """A detector that detects nothing (test plugin).

    Parameters
    ----------
    threshold : float
        A bounded parameter, in (0, 1].
    passes : int
        How many passes, at least 1.
    """

    display_name = "Dummy (test plugin)"

    def __init__(self, threshold: Annotated[float, Field(gt=0, le=1)] = 0.5, passes: Annotated[int, Field(ge=1)] = 1):
        self.threshold = threshold
        self.passes = passes
