"""Job evaluations as JSON with a schema version: what an evaluate job stores and a run combines.

Reading a stored file never executes code. Values are tagged: numpy arrays
and scalars carry their dtype and raw bytes (exact, NaN included), tables are Parquet bytes,
dataclasses name their class, which must be a dataclass defined in omnibench or in a module
already loaded (a registered plugin family); anything else is refused.
"""

from __future__ import annotations

import base64
import dataclasses
import importlib
import io
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from omnibench import storage
from omnibench.errors import OmnibenchError
from omnibench.evaluation.api import JobEvaluation

#: Version of the stored job-evaluation format.
SCHEMA_VERSION = 1
_KINDS = frozenset({"float", "tuple", "dict", "ndarray", "npscalar", "frame", "dataclass"})


class StoredFormatError(ValueError):
    """A stored value that is not in the format this module writes."""


def encode(value: Any) -> Any:
    """A JSON-ready form of ``value`` (see the module docstring for what is accepted)."""
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, int) and not isinstance(value, np.integer):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else {"$": "float", "v": repr(value)}
    if isinstance(value, np.ndarray):
        if value.dtype.hasobject:
            raise StoredFormatError(f"object array cannot be stored (shape {value.shape})")
        arr = np.ascontiguousarray(value)
        return {"$": "ndarray", "dtype": arr.dtype.str, "shape": list(arr.shape),
                "b": base64.b64encode(arr.tobytes()).decode("ascii")}
    if isinstance(value, np.generic):
        return {"$": "npscalar", "dtype": value.dtype.str, "b": base64.b64encode(value.tobytes()).decode("ascii")}
    if isinstance(value, pd.DataFrame):
        buf = io.BytesIO()
        value.to_parquet(buf, engine="pyarrow")
        return {"$": "frame", "b": base64.b64encode(buf.getvalue()).decode("ascii")}
    if isinstance(value, list):
        return [encode(v) for v in value]
    if isinstance(value, tuple):
        return {"$": "tuple", "v": [encode(v) for v in value]}
    if isinstance(value, dict):
        return {"$": "dict", "v": [[encode(k), encode(v)] for k, v in value.items()]}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        cls = type(value)
        return {"$": "dataclass", "cls": f"{cls.__module__}:{cls.__qualname__}",
                "v": {f.name: encode(getattr(value, f.name)) for f in dataclasses.fields(value)}}
    raise StoredFormatError(f"a {type(value).__name__} cannot be stored")


def decode(data: Any) -> Any:
    """The value :func:`encode` produced ``data`` from; a malformed form raises :class:`StoredFormatError`."""
    if data is None or isinstance(data, bool | int | float | str):
        return data
    if isinstance(data, list):
        return [decode(v) for v in data]
    if not isinstance(data, dict) or data.get("$") not in _KINDS:
        raise StoredFormatError("unknown value")
    kind = data["$"]
    try:
        if kind == "float":
            return float(data["v"])
        if kind == "tuple":
            return tuple(decode(v) for v in data["v"])
        if kind == "dict":
            return {_hashable(decode(k)): decode(v) for k, v in data["v"]}
        if kind == "ndarray":
            dtype = _plain_dtype(data["dtype"])
            raw = base64.b64decode(data["b"], validate=True)
            return np.frombuffer(raw, dtype=dtype).reshape([int(n) for n in data["shape"]]).copy()
        if kind == "npscalar":
            return np.frombuffer(base64.b64decode(data["b"], validate=True), dtype=_plain_dtype(data["dtype"]))[0]
        if kind == "frame":
            return pd.read_parquet(io.BytesIO(base64.b64decode(data["b"], validate=True)), engine="pyarrow")
        return _dataclass(data["cls"], {k: decode(v) for k, v in data["v"].items()})
    except StoredFormatError:
        raise
    except Exception as exc:  # any malformed payload: base64, dtype, shape, Parquet bytes, field names
        raise StoredFormatError(f"malformed {kind} value ({type(exc).__name__})") from None


def _hashable(key: Any) -> Any:
    if isinstance(key, list | dict):
        raise StoredFormatError("unhashable mapping key")
    return key


def _plain_dtype(text: str) -> np.dtype:
    dtype = np.dtype(str(text))
    if dtype.hasobject or dtype.fields is not None:
        raise StoredFormatError(f"dtype {text!r} is not a plain numeric dtype")
    return dtype


def _dataclass(name: str, fields: dict[str, Any]) -> Any:
    module_name, _, qualname = str(name).partition(":")
    if module_name.startswith("omnibench.") or module_name == "omnibench":
        module = importlib.import_module(module_name)
    elif module_name in sys.modules:
        module = sys.modules[module_name]
    else:
        raise StoredFormatError(f"class {name!r} is not from a loaded module")
    cls: Any = module
    for part in qualname.split("."):
        cls = getattr(cls, part, None)
    if not (isinstance(cls, type) and dataclasses.is_dataclass(cls)):
        raise StoredFormatError(f"{name!r} is not a dataclass")
    expected = {f.name for f in dataclasses.fields(cls)}
    if set(fields) != expected:
        raise StoredFormatError(f"fields of {name!r} do not match")
    obj = cls.__new__(cls)
    for key, value in fields.items():
        object.__setattr__(obj, key, value)
    return obj


def write_evaluations(path: str | Path, evaluations: list[JobEvaluation]) -> Path:
    """Atomically write ``evaluations`` as JSON (schema :data:`SCHEMA_VERSION`)."""
    payload = {"schema": SCHEMA_VERSION, "evaluations": [encode(e) for e in evaluations]}
    return storage.write_text(path, json.dumps(payload, sort_keys=True, allow_nan=False) + "\n")


def read_evaluations(path: str | Path, match_tables: bool = True, counts: bool = True) -> list[JobEvaluation]:
    """The job evaluations stored at ``path``; a file in another format or version is an OmnibenchError.

    With ``match_tables`` false the per-frame match tables are not decoded: each evaluation's ``matches_frame`` is
    an empty table. Combining needs only the families' counts, and a clip's match tables are the largest part of
    the file (the job folder keeps them as ``matches-<k>.parquet`` too); at [P]'s scale decoding them for every
    job at once is what bounded a combine's memory (``docs/scale.md``). With ``counts`` false the families'
    counts are not decoded either (``counts`` is empty): what the runner reads of a combination its executor makes.
    """
    data = storage.read_json(path, "job evaluation")
    if not isinstance(data, dict) or data.get("schema") != SCHEMA_VERSION:
        raise OmnibenchError(str(path), f"job evaluation schema {data.get('schema') if isinstance(data, dict) else None!r}"
                                        f" is not {SCHEMA_VERSION} (recompute with --force)")
    encoded = data.get("evaluations", [])
    skipped = []
    if not match_tables or not counts:
        for entry in encoded if isinstance(encoded, list) else []:
            fields = entry.get("v") if isinstance(entry, dict) else None
            if not counts and isinstance(fields, dict) and "counts" in fields:
                fields["counts"] = {"$": "dict", "v": []}
            if not match_tables and isinstance(fields, dict) and "matches_frame" in fields:
                fields["matches_frame"] = None
                skipped.append(entry)
    try:
        out = [decode(e) for e in encoded]
    except StoredFormatError as exc:
        raise OmnibenchError(str(path), f"malformed job evaluation: {exc}") from None
    if not all(isinstance(e, JobEvaluation) for e in out):
        raise OmnibenchError(str(path), "malformed job evaluation: not a job evaluation")
    if skipped:
        for evaluation in out:
            object.__setattr__(evaluation, "matches_frame", pd.DataFrame())
    return out
