"""Issue-15 acceptance bound on live tracks: per frame, ``live tracks - (2 x annotated objects + 10)``.

A tracker whose tracks end carries at most about as many live tracks as there are objects;
the bound allows twice the annotated objects of the frame plus 10. Annotated objects are
the frame's ground-truth objects that are not ignored and have a visible part.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from omnibench.clips.model import GroundTruthObject


def annotated_counts(ground_truth: Mapping[int, Sequence[GroundTruthObject]]) -> dict[int, int]:
    """Frame index -> number of annotated objects (not ignored, visibility > 0)."""
    return {f: sum(1 for o in objs if not o.ignore and o.visibility > 0) for f, objs in ground_truth.items()}


def live_track_excess(tracks: pd.DataFrame, annotated: Mapping[int, int], frames: Sequence[int]) -> np.ndarray:
    """Per frame of ``frames``: reported tracks (rows of the tracks table) minus ``2 x annotated + 10``."""
    live = tracks.groupby("frame").size()
    return np.array([int(live.get(f, 0)) - (2 * annotated.get(f, 0) + 10) for f in frames], dtype=int)
