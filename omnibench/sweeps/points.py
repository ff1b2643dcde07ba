"""One point of a sweep: a configured component with the swept parameter values it was given.

A sweep (the ``sweep:`` section of a config) expands into ordinary detector or tracker
entries of the run, one per point, each with a label of its own. :class:`SweepPoint`
records which entry of the config a point came from and which values of the swept
parameters it holds, so that the results of a run can be read back as a table of
points (:mod:`omnibench.sweeps.results`). The points of a run are stored in its run
directory as ``sweep_points.json``.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from omnibench import storage
from omnibench.errors import OmnibenchError

#: File of a run directory that lists the run's sweep points (absent when the run has no sweep).
SWEEP_POINTS = "sweep_points.json"


@dataclass(frozen=True)
class SweepPoint:
    """A point of a sweep.

    Parameters
    ----------
    label : str
        The label of the point's entry in the run (a method label of ``metrics.json``; for a
        tracker point the method label is ``<detector label>+<label>``).
    method : str
        The label of the swept config entry the point belongs to (``proposed``, ``con1`` ...).
    component : str
        The registered component name.
    kind : {"detector", "tracker"}
        Which registry the component belongs to.
    params : dict
        The values of the swept parameters at this point (the other parameters are the entry's own).
    """

    label: str
    method: str
    component: str
    kind: Literal["detector", "tracker"]
    params: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready mapping."""
        return {"label": self.label, "method": self.method, "component": self.component, "kind": self.kind,
                "params": dict(self.params)}

    @classmethod
    def from_json(cls, data: Any, where: str) -> SweepPoint:
        """Read a point written by :meth:`to_json`; a malformed one raises OmnibenchError naming ``where``."""
        keys = ("label", "method", "component", "kind", "params")
        if not isinstance(data, dict) or any(k not in data for k in keys):
            raise OmnibenchError(where, f"a sweep point needs the keys {', '.join(keys)}")
        if data["kind"] not in ("detector", "tracker") or not isinstance(data["params"], dict):
            raise OmnibenchError(where, "a sweep point's kind is 'detector' or 'tracker' and its params a mapping")
        return cls(str(data["label"]), str(data["method"]), str(data["component"]), data["kind"], dict(data["params"]))


def save_points(run_dir: str | Path, points: Iterable[SweepPoint]) -> Path:
    """Write the points of a run to ``<run_dir>/sweep_points.json`` (atomically)."""
    return storage.write_json(Path(run_dir) / SWEEP_POINTS, {"points": [p.to_json() for p in points]})


def load_points(run_dir: str | Path) -> list[SweepPoint]:
    """The sweep points of a run directory; an empty list when the run has no sweep."""
    path = Path(run_dir) / SWEEP_POINTS
    if not path.is_file():
        return []
    data = storage.read_json(path, "sweep points")
    if not isinstance(data, dict) or not isinstance(data.get("points"), list):
        raise OmnibenchError(str(path), "expected a mapping with a 'points' list")
    return [SweepPoint.from_json(p, f"{path}: points[{i}]") for i, p in enumerate(data["points"])]
