"""The paper's reported numbers, shown beside a run's results and never as if measured.

[P] reports its results mostly in figures; the few numbers it states are kept in
``paper_reference.json`` (shipped with the package; ``reports/paper_reference.json`` in
the repository is the same file) with the section each comes from:
Table 1 false-positive rates (Sec. V-C), the 1.67 px mean position difference and the
1.8 % matching error rate (Sec. V-B), 28 ms/frame at 640x480 on a 3.4 GHz Core i7
(Secs. V-A, V-B) and the qualitative "very high within 25 m" detection rate (Fig. 16).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import Any

#: The paper's method keys, in the order of its Table 1.
PAPER_METHODS: tuple[str, ...] = ("con1", "con2", "con3", "proposed")
_PAPER_LABELS = {"con1": "Con 1", "con2": "Con 2", "con3": "Con 3", "proposed": "Proposed"}


@dataclass(frozen=True)
class PaperReference:
    """The reference values of [P] with their source sections.

    Parameters
    ----------
    fp_rate_percent : dict of str to float
        Table 1: false-positive rate per paper method (keys :data:`PAPER_METHODS`).
    fp_section : str
        Where the FP rates are stated.
    mean_position_difference_px : float
        Sec. V-B: mean difference between estimated and detected positions.
    matching_error_rate_percent : float
        Sec. V-B: mean matching error rate.
    ms_per_frame : float
        Sec. V-B: average processing time per frame.
    image_size : tuple of int
        Sec. V-A: image size the time refers to.
    machine : str
        Sec. V-A: the computer the time refers to.
    detection_rate_qualitative : str
        Sec. V-B, Fig. 16: the paper's only statement about detection rates.
    detection_rate_within_m : float
        The distance that statement refers to.
    raw : dict
        The whole JSON document (quotes and sections of every entry).
    """

    fp_rate_percent: dict[str, float]
    fp_section: str
    mean_position_difference_px: float
    matching_error_rate_percent: float
    ms_per_frame: float
    image_size: tuple[int, int]
    machine: str
    detection_rate_qualitative: str
    detection_rate_within_m: float
    raw: dict[str, Any]

    def section(self, key: str) -> str:
        """The paper section a top-level entry (``false_positive_rate_percent`` ...) comes from."""
        return str(self.raw[key]["section"])

    def fp_rate_for(self, component_name: str) -> float | None:
        """Table 1 value of the paper method a detector reproduces, or None for methods the paper lacks."""
        key = paper_method_key(component_name)
        return None if key is None else self.fp_rate_percent[key]


def paper_method_key(component_name: str) -> str | None:
    """The paper method (``con1`` ... ``proposed``) a registered detector name stands for.

    Names are compared lower-case without punctuation, and a trailing ``r`` (the
    reconstruction suffix of ``Con1-R``) is ignored: ``Con1-R``, ``con1`` and ``con_1``
    all map to ``con1``. Other detectors ([S1]-[S3], baselines) map to None.
    """
    norm = re.sub(r"[^a-z0-9]", "", component_name.lower())
    for key in PAPER_METHODS:
        if norm in (key, key + "r"):
            return key
    return None


def paper_method_label(key: str) -> str:
    """How the paper names a method (``Con 1`` ... ``Proposed``)."""
    return _PAPER_LABELS[key]


@lru_cache(maxsize=1)
def load_paper_reference() -> PaperReference:
    """Read the packaged ``paper_reference.json``."""
    text = resources.files("omnibench.reporting").joinpath("paper_reference.json").read_text(encoding="utf-8")
    return parse_paper_reference(json.loads(text))


def parse_paper_reference(raw: dict[str, Any]) -> PaperReference:
    """Build a :class:`PaperReference` from the JSON document."""
    fp = raw["false_positive_rate_percent"]
    timing = raw["processing_time_ms_per_frame"]
    dr = raw["detection_rate"]
    return PaperReference(
        fp_rate_percent={k: float(v) for k, v in fp["values"].items()},
        fp_section=str(fp["section"]),
        mean_position_difference_px=float(raw["mean_position_difference_px"]["value"]),
        matching_error_rate_percent=float(raw["matching_error_rate_percent"]["value"]),
        ms_per_frame=float(timing["value"]),
        image_size=(int(timing["image_size"][0]), int(timing["image_size"][1])),
        machine=str(timing["machine"]),
        detection_rate_qualitative=str(dr["qualitative"]),
        detection_rate_within_m=float(dr["within_m"]),
        raw=raw,
    )
