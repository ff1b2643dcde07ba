"""Class maps: a dataset's labels to the canonical classes.

Every dataset label (``docs/formats.md``) is mapped to one of
:data:`~omnibench.clips.model.CANONICAL_CLASSES` (``vehicle, pedestrian, cyclist,
wheelchair, other``) through a class map, given by a clip manifest or a format's
default. A label that the map does not know is an error naming the file and line,
never silently dropped; a map entry may be ``null`` (YAML ``~``) to say "this label is
not an object" (MOTChallenge occluders, for instance), and only then is a row skipped.
Canonical names always map to themselves.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from omnibench.clips.model import CANONICAL_CLASSES
from omnibench.errors import OmnibenchError

DROP = None
"""Map value meaning "rows with this label are not objects"."""

COMMON_LABELS: dict[str, str | None] = {
    "car": "vehicle", "truck": "vehicle", "bus": "vehicle", "van": "vehicle", "motorcycle": "vehicle",
    "motorbike": "vehicle", "vehicle": "vehicle", "person": "pedestrian", "pedestrian": "pedestrian",
    "bicycle": "cyclist", "bike": "cyclist", "cyclist": "cyclist", "rider": "cyclist", "wheelchair": "wheelchair",
    "other": "other",
}
"""Default map of label names (CVAT, COCO) when no manifest gives one."""

MOT17_LABELS: dict[str, str | None] = {
    "1": "pedestrian", "2": "cyclist", "3": "vehicle", "4": "cyclist", "5": "vehicle", "6": "vehicle",
    "7": "pedestrian", "8": "other", "9": DROP, "10": DROP, "11": DROP, "12": DROP, "13": "pedestrian",
}
"""Default map of MOTChallenge (MOT16/17) class codes: 1 pedestrian, 2 person on vehicle, 3 car,
4 bicycle, 5 motorbike, 6 non-motorized vehicle, 7 static person, 8 distractor, 9-12 occluders
and reflections (not objects), 13 crowd."""


class ClassMap:
    """A map from dataset labels (strings) to canonical classes.

    Parameters
    ----------
    mapping : mapping of str to str or None
        Dataset label -> canonical class, or None for "not an object".
    where : str
        Where the map was defined (for errors about the map itself).

    Raises
    ------
    OmnibenchError
        When a value is not a canonical class.
    """

    def __init__(self, mapping: Mapping[Any, str | None], where: str = "class map") -> None:
        self._map: dict[str, str | None] = {}
        for label, cls in mapping.items():
            if cls is not None and cls not in CANONICAL_CLASSES:
                raise OmnibenchError(f"{where}.{label}", f"{cls!r} is not a canonical class "
                                     f"({', '.join(CANONICAL_CLASSES)}, or null to drop the label)")
            self._map[str(label).strip()] = cls
        for cls in CANONICAL_CLASSES:
            self._map.setdefault(cls, cls)

    def canonical(self, label: object, where: str) -> str | None:
        """The canonical class of ``label`` (None = not an object).

        Raises
        ------
        OmnibenchError
            At ``where`` (file and line) for a label the map does not know.
        """
        key = str(label).strip()
        if key in self._map:
            return self._map[key]
        known = ", ".join(sorted(k for k in self._map if k not in CANONICAL_CLASSES)) or "none"
        raise OmnibenchError(where, f"unknown class label {key!r}: not in the class map (mapped labels: {known})")
