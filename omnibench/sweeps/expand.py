"""The ``sweep:`` section of a config and its expansion into points (``docs/sweeps.md``).

A sweep names config entries by label and, for each, the values of some of its
parameters: a ``grid`` (every combination of the listed values, parameters taken in the
order of their names, the last varying fastest) or a seeded ``sample`` of ``points`` points over a
``space`` (``random``: independent uniform draws; ``latin_hypercube``: each parameter's
range cut into ``points`` equal strata, one draw per stratum, the strata paired at random).
A numeric parameter of a space is a range ``{low, high, log}`` (``log``: uniform in the
logarithm; ``low > 0``), any parameter a list of values to choose from (booleans,
choices). Every value of every point is validated with the component's registered
parameter types, errors naming the key path (``sweep.proposed.grid.var_threshold[2]``).

RECON (the issue leaves these open; our choices):

* A sampled value of an integer parameter is rounded to the nearest integer and a sampled
  float to 4 significant digits, so that a label shows exactly the value that ran; points
  that coincide after rounding are run once (the first is kept), so a sample may have
  fewer than ``points`` points.
* A point's label is ``<entry label>[<name>=<value>,...]`` with the parameters sorted by
  name (``proposed[min_contour_length=15,var_threshold=8]``): readable, unique within the
  entry, and the same on every expansion, also of the config a run directory's manifest
  holds (JSON with sorted keys; the sample's draws follow the same order), so ``--resume``
  gives the same points.
* The swept entry itself does not run, unless ``include_base: true``: its default values
  are normally one point of the grid, and running it twice would cost a job for nothing.
* Trackers attached to a swept detector do not follow its points unless the detector's
  sweep says ``trackers: true`` (they run on the base entry when it is kept); a sweep of
  DR-FP operating points needs the detector only, and a tracker per point multiplies its
  cost. A tracker sweep runs every tracker point on each detector the tracker is attached
  to, in the same detection pass.

The section's models are declared here and used by :class:`omnibench.config.Config`;
:func:`expand_entry` is called by :func:`omnibench.config.validate_mapping`.
"""

from __future__ import annotations

import difflib
import itertools
import math
import typing
from typing import Annotated, Any, Literal

import numpy as np
import pydantic
from pydantic import BaseModel, ConfigDict, Field, model_validator

from omnibench.clips.limits import MAX_SEED
from omnibench.errors import OmnibenchError
from omnibench.evaluation.params import NUMBER, StrictBool
from omnibench.registry import Registry
from omnibench.sweeps.points import SweepPoint

#: Most points one config may sweep (all entries together): beyond it a sweep is refused before anything runs.
MAX_POINTS = 512
#: Significant digits a sampled float keeps.
FLOAT_DIGITS = 4

_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False)


def _range_or_list_schema(schema: dict[str, Any]) -> None:
    """JSON Schema of a :class:`Dimension`: the range mapping, or the plain list of values it also accepts."""
    mapping = dict(schema)
    schema.clear()
    schema.update(title=mapping.pop("title", "Dimension"), description=mapping.pop("description", ""),
                  anyOf=[mapping, {"type": "array", "minItems": 1}])


class Dimension(BaseModel):
    """One parameter of a sampled space: a numeric range ``{low, high, log}`` or a list of values.

    A range is uniform in ``[low, high]`` (in the logarithm with ``log``, which needs
    ``low > 0``); a list (written as a YAML list) is chosen from uniformly.
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, json_schema_extra=_range_or_list_schema)
    low: Annotated[float, NUMBER] | None = None
    high: Annotated[float, NUMBER] | None = None
    log: StrictBool = False
    values: list[Any] | None = None

    @model_validator(mode="before")
    @classmethod
    def _from_list(cls, data: Any) -> Any:
        return {"values": data} if isinstance(data, list) else data

    @model_validator(mode="after")
    def _range_or_values(self) -> Dimension:
        if self.values is not None:
            if self.low is not None or self.high is not None or self.log:
                raise ValueError("give a range (low, high, log) or a list of values, not both")
            if not self.values:
                raise ValueError("a list of values needs at least one value")
            return self
        if self.low is None or self.high is None:
            raise ValueError("a range needs low and high (or give a list of values)")
        if not self.low < self.high:
            raise ValueError(f"low must be below high (got {self.low} and {self.high})")
        if self.log and self.low <= 0:
            raise ValueError(f"a log range needs low > 0 (got {self.low})")
        return self


class SweepEntry(BaseModel):
    """The sweep of one config entry: a ``grid``, or a ``sample`` of ``points`` over a ``space``.

    Parameters
    ----------
    grid : dict or None
        Parameter name -> list of values; every combination is a point.
    sample : {"random", "latin_hypercube"} or None
        How a space is sampled.
    points : int or None
        Points to draw from the space.
    seed : int
        Seed of the sample, ``0 ..`` :data:`~omnibench.clips.limits.MAX_SEED`.
    space : dict or None
        Parameter name -> ``{low, high, log}`` or a list of values.
    include_base : bool
        Also run the swept entry with its own parameters.
    trackers : bool
        Detector sweeps only: the trackers attached to the detector run on every point.
    """

    model_config = _STRICT
    grid: dict[str, Annotated[list[Any], Field(min_length=1)]] | None = None
    sample: Literal["random", "latin_hypercube"] | None = None
    points: Annotated[int, Field(ge=1, le=MAX_POINTS), NUMBER] | None = None
    seed: Annotated[int, Field(ge=0, le=MAX_SEED), NUMBER] = 0
    space: dict[str, Dimension] | None = None
    include_base: StrictBool = False
    trackers: StrictBool = False

    @model_validator(mode="after")
    def _one_kind(self) -> SweepEntry:
        sampled = (self.sample, self.points, self.space)
        if self.grid is not None:
            if any(v is not None for v in sampled):
                raise ValueError("give either a grid or a sample (sample, points, space), not both")
            if not self.grid:
                raise ValueError("a grid needs at least one parameter")
        elif any(v is None for v in sampled) or not self.space:
            raise ValueError("a sweep needs a grid, or a sample with points and a space of at least one parameter")
        return self

    @property
    def names(self) -> list[str]:
        """The swept parameters, sorted by name (a mapping's order does not survive the run manifest)."""
        return sorted(self.grid if self.grid is not None else self.space or {})

    def size(self) -> int:
        """Points before duplicates are dropped (a grid's product, or ``points``)."""
        if self.grid is not None:
            return math.prod(len(v) for v in self.grid.values())
        return int(self.points or 0)


def expand_entry(entry: SweepEntry, label: str, component: str, params: dict[str, Any], reg: Registry,
                 where: str) -> list[SweepPoint]:
    """The points of one swept entry, each value validated with the registry.

    Parameters
    ----------
    entry : SweepEntry
        The entry's sweep.
    label : str
        The swept entry's label (the points' ``method``).
    component : str
        Its registered component name.
    params : dict
        Its own parameters (a point's values replace these, the others stay).
    reg : Registry
        ``registry.detectors`` or ``registry.trackers``.
    where : str
        Key path of the entry's sweep in messages (``configs/x.yaml: sweep.proposed``).

    Raises
    ------
    OmnibenchError
        Unknown parameter (with a suggestion), a value the parameter's type refuses, a range
        over a non-numeric parameter, a value listed twice in a grid.
    """
    info = reg.get(component, where)
    known = [p.name for p in info.params]
    section = "grid" if entry.grid is not None else "space"
    for name in entry.names:
        if name not in known:
            close = difflib.get_close_matches(name, known, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else f" (parameters: {', '.join(known) or 'none'})"
            raise OmnibenchError(f"{where}.{section}.{name}", f"unknown parameter of {reg.kind} {component!r}{hint}")
    if entry.grid is not None:
        columns = [_grid_values(reg, component, name, entry.grid[name], f"{where}.grid.{name}") for name in entry.names]
        combos = list(itertools.product(*columns))
    else:
        combos = _sample(entry, reg, component, info.model, f"{where}.space")
    kind: Literal["detector", "tracker"] = "detector" if reg.kind == "detector" else "tracker"
    points: list[SweepPoint] = []
    seen: set[tuple[str, ...]] = set()
    for values in combos:
        point = dict(zip(entry.names, values, strict=True))
        key = tuple(format_value(v) for v in values)
        if key in seen:
            continue
        seen.add(key)
        point_label = f"{label}[{','.join(f'{n}={t}' for n, t in zip(entry.names, key, strict=True))}]"
        reg.validate(component, {**params, **point}, where=f"{where}: point {point_label}")
        points.append(SweepPoint(point_label, label, component, kind, point))
    return points


def format_value(value: Any) -> str:
    """A parameter value as it appears in a point's label (``true``, ``none``, ``8``, ``0.05``, ``mean``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "none"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def _validated(reg: Registry, component: str, name: str, value: Any, where: str) -> Any:
    """``value`` coerced by the parameter's registered type; a refused one raises naming ``where``."""
    try:
        return reg.validate(component, {name: value})[name]
    except OmnibenchError as exc:
        raise OmnibenchError(where, exc.what) from None


def _grid_values(reg: Registry, component: str, name: str, values: list[Any], where: str) -> list[Any]:
    out: list[Any] = []
    for i, value in enumerate(values):
        checked = _validated(reg, component, name, value, f"{where}[{i}]")
        if any(format_value(checked) == format_value(v) for v in out):
            raise OmnibenchError(f"{where}[{i}]", f"value {value!r} is listed twice")
        out.append(checked)
    return out


def _sample(entry: SweepEntry, reg: Registry, component: str, model: type[pydantic.BaseModel],
            where: str) -> list[tuple[Any, ...]]:
    """``entry.points`` seeded draws from the space, one column per parameter (see the module docstring)."""
    space = entry.space or {}
    n = int(entry.points or 0)
    rng = np.random.default_rng(entry.seed)
    columns: list[list[Any]] = []
    for name in entry.names:
        dim = space[name]
        if entry.sample == "latin_hypercube":
            u = (rng.permutation(n) + rng.random(n)) / n
        else:
            u = rng.random(n)
        if dim.values is None:
            low, high = float(dim.low or 0.0), float(dim.high or 0.0)
            integer = _numeric_kind(model, name, f"{where}.{name}")
            for end, bound in (("low", low), ("high", high)):
                _validated(reg, component, name, int(bound) if integer and bound == int(bound) else bound,
                           f"{where}.{name}.{end}")
            raw = np.exp(np.log(low) + u * (np.log(high) - np.log(low))) if dim.log else low + u * (high - low)
            values = [min(max(_rounded(float(v), integer), low), high) for v in raw]
            columns.append([_validated(reg, component, name, int(v) if integer else v, f"{where}.{name}")
                            for v in values])
        else:
            choices = [_validated(reg, component, name, v, f"{where}.{name}[{i}]") for i, v in enumerate(dim.values)]
            columns.append([choices[min(int(x * len(choices)), len(choices) - 1)] for x in u])
    return list(zip(*columns, strict=True))


def _rounded(value: float, integer: bool) -> float:
    return float(round(value)) if integer else float(f"{value:.{FLOAT_DIGITS}g}")


def _numeric_kind(model: type[pydantic.BaseModel], name: str, where: str) -> bool:
    """True for an integer parameter, False for a float one; a range over any other type is refused."""
    found: set[type] = set()

    def walk(ann: Any) -> None:
        origin = typing.get_origin(ann)
        if origin is typing.Annotated:
            walk(typing.get_args(ann)[0])
        elif origin is not None and origin is not typing.Literal:
            for arg in typing.get_args(ann):
                walk(arg)
        elif ann in (int, float, bool):
            found.add(ann)

    walk(model.model_fields[name].annotation)
    if float in found:
        return False
    if int in found:
        return True
    raise OmnibenchError(where, "a range needs a numeric parameter; list the values to choose from instead")
