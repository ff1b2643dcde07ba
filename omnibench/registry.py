"""Registries of components (detectors, trackers, metrics, classifiers) by name.

Every kind of component registers the same way: ``@registry.<kind>.register("name")``
on the class, in a module of the kind's built-in package; every module of that package
is imported when the registry is first used, so there is no import list to keep. A
component is a class whose ``__init__`` takes typed keyword parameters (ranges as
``Annotated[int, Field(ge=1)]``), or that declares them as a pydantic model ``Params``
(the metric families), and whose numpydoc docstring documents them. The registry
derives everything else from that: the one-line summary and the parameter table of
``omnibench list``, and the validation of ``params`` in a config, so a misspelt or
out-of-range parameter is caught before anything runs. Every number is taken by type (a
boolean is not 1, a flag takes only ``true`` or ``false``), and an integer parameter without an
upper bound of its own is at most :data:`MAX_INT_PARAMETER` (and at least its negative less one):
components hand their integers to compiled code, where a larger one would overflow a C int
(``docs/config.md``, Bounds).

Third-party components arrive through the entry-point groups ``omnibench.detectors``,
``omnibench.trackers`` and ``omnibench.metrics`` (``docs/plugins.md``); :meth:`Registry.load_entry_point` is
the single path by which an entry point becomes a registered component (the tests use it directly).
"""

from __future__ import annotations

import difflib
import importlib
import inspect
import pkgutil
from dataclasses import dataclass
from importlib.metadata import EntryPoint, entry_points
from typing import Any, Generic, TypeVar, get_type_hints

import pydantic

from omnibench.errors import OmnibenchError

T = TypeVar("T")

#: Largest value of an integer parameter that declares no upper bound of its own (a C ``int``).
MAX_INT_PARAMETER = 2**31 - 1


def _plain_number(value: Any) -> Any:
    """Refuse a boolean or bytes where a number is expected (pydantic would take ``true`` as 1, YAML ``!!binary``
    bytes as text); numbers, and YAML 1.1's unsigned-exponent floats (``1e9``, a string), pass on."""
    if isinstance(value, bool | bytes | bytearray):
        raise ValueError(f"expected a number, got {value!r}")
    return value


#: The last metadata of a number (``Annotated[int, Field(ge=..., le=...), NUMBER]``: after the bounds, so that the
#: JSON Schema shows them): ``true`` is not 1.
NUMBER = pydantic.BeforeValidator(_plain_number)


@dataclass(frozen=True)
class ParamInfo:
    """One constructor parameter of a component."""

    name: str
    type_repr: str
    default: Any
    doc: str


@dataclass(frozen=True)
class ComponentInfo:
    """A registered component: its class and what the registry read from it."""

    name: str
    cls: type
    summary: str
    params: tuple[ParamInfo, ...]
    model: type[pydantic.BaseModel]
    origin: str

    @property
    def display_name(self) -> str:
        """The class's display name, or the registered name."""
        return getattr(self.cls, "display_name", "") or self.name


class Registry(Generic[T]):
    """Components of one kind, by name.

    Parameters
    ----------
    kind : str
        ``detector``, ``tracker`` or ``metric`` (used in messages).
    builtin_module : str
        Package whose modules (all of them, found by walking it) register the built-in components.
    entry_point_group : str or None
        Entry-point group searched for plugins.
    """

    def __init__(self, kind: str, builtin_module: str, entry_point_group: str | None) -> None:
        self.kind = kind
        self._builtin_module = builtin_module
        self._group = entry_point_group
        self._components: dict[str, ComponentInfo] = {}
        self._loaded = False

    def register(self, name: str):
        """Class decorator registering a component under ``name``."""

        def deco(cls: type) -> type:
            self.add(name, cls, origin=cls.__module__)
            return cls

        return deco

    def add(self, name: str, cls: type, origin: str) -> ComponentInfo:
        """Register ``cls`` under ``name``; a second, different class for one name is an error."""
        existing = self._components.get(name)
        if existing is not None and existing.cls is not cls:
            raise OmnibenchError(origin, f"{self.kind} name {name!r} is already taken by {existing.origin}")
        info = _describe(name, cls, origin)
        self._components[name] = info
        return info

    def load_entry_point(self, ep: EntryPoint) -> ComponentInfo:
        """Load one entry point and register the class it names under the entry point's name."""
        try:
            cls = ep.load()
        except Exception as exc:  # a broken plugin must not take the whole CLI down silently
            raise OmnibenchError(f"entry point {ep.group}:{ep.name}", f"cannot load {ep.value}: {exc}") from exc
        if not inspect.isclass(cls):
            raise OmnibenchError(f"entry point {ep.group}:{ep.name}", f"{ep.value} is not a class")
        return self.add(ep.name, cls, origin=f"plugin {ep.value}")

    def _ensure_loaded(self) -> None:
        if self._loaded:
            return
        self._loaded = True
        for module in builtin_modules(self._builtin_module):
            importlib.import_module(module)
        if self._group:
            for ep in entry_points(group=self._group):
                if ep.name not in self._components:
                    self.load_entry_point(ep)

    def names(self) -> list[str]:
        """Registered names, sorted."""
        self._ensure_loaded()
        return sorted(self._components)

    def infos(self) -> list[ComponentInfo]:
        """Registered components, sorted by name."""
        return [self._components[n] for n in self.names()]

    def get(self, name: str, where: str = "") -> ComponentInfo:
        """Look up a component; an unknown name raises with close matches."""
        self._ensure_loaded()
        try:
            return self._components[name]
        except KeyError:
            close = difflib.get_close_matches(name, self._components, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else f" (known: {', '.join(sorted(self._components))})"
            raise OmnibenchError(where or self.kind, f"unknown {self.kind} {name!r}{hint}") from None

    def validate(self, name: str, params: dict[str, Any], where: str = "") -> dict[str, Any]:
        """Validate ``params`` against the component's signature; return them coerced.

        Raises
        ------
        OmnibenchError
            Naming ``<where>.<param>`` and the problem (unknown parameter with a
            suggestion, wrong type, out of range).
        """
        info = self.get(name, where)
        known = [p.name for p in info.params]
        for key in params:
            if key not in known:
                close = difflib.get_close_matches(key, known, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else f" (parameters: {', '.join(known) or 'none'})"
                raise OmnibenchError(f"{where}.{key}" if where else key, f"unknown parameter of {self.kind} {name!r}{hint}")
        try:
            model = info.model(**params)
        except pydantic.ValidationError as exc:
            err = exc.errors()[0]
            loc = ".".join(str(p) for p in err["loc"])
            msg = err["msg"].removeprefix("Value error, ")
            raise OmnibenchError(f"{where}.{loc}" if where else loc,
                                 msg if err["type"] == "value_error" else f"{msg} (got {err.get('input')!r})") from None
        return {k: getattr(model, k) for k in params}

    def create(self, name: str, params: dict[str, Any] | None = None, where: str = "") -> T:
        """Validate ``params`` and construct the component."""
        params = self.validate(name, dict(params or {}), where)
        return self.get(name).cls(**params)


def builtin_modules(package: str) -> list[str]:
    """The package and every module below it, sorted (what a registry imports to find its built-ins).

    Modules named ``*_kernel`` hold compiled loops and register nothing; they are left out, so that
    listing or validating components does not import numba.
    """
    pkg = importlib.import_module(package)
    found = [m.name for m in pkgutil.walk_packages(getattr(pkg, "__path__", []), prefix=f"{package}.")
             if not m.name.endswith("_kernel")]
    return [package, *sorted(found)]


def _describe(name: str, cls: type, origin: str) -> ComponentInfo:
    declared = getattr(cls, "Params", None)
    if isinstance(declared, type) and issubclass(declared, pydantic.BaseModel):
        return _describe_model(name, cls, declared, origin)
    sig = inspect.signature(cls.__init__)
    try:
        hints = get_type_hints(cls.__init__, include_extras=True)
    except Exception:
        hints = {}
    docs = _numpydoc_params(inspect.getdoc(cls) or "")
    fields: dict[str, Any] = {}
    params: list[ParamInfo] = []
    for pname, p in sig.parameters.items():
        if pname == "self" or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        ann = hints.get(pname, Any)
        default = ... if p.default is inspect.Parameter.empty else p.default
        fields[pname] = (_by_type(ann), default)
        params.append(ParamInfo(pname, _type_repr(ann), None if default is ... else default, docs.get(pname, "")))
    config = pydantic.ConfigDict(extra="forbid", arbitrary_types_allowed=True, allow_inf_nan=False)
    model = pydantic.create_model(f"{cls.__name__}Params", __config__=config, **fields)
    summary = (inspect.getdoc(cls) or "").strip().splitlines()
    return ComponentInfo(name, cls, summary[0] if summary else "", tuple(params), model, origin)


def _describe_model(name: str, cls: type, model: type[pydantic.BaseModel], origin: str) -> ComponentInfo:
    """A component whose parameters are the fields of its pydantic ``Params`` model."""
    docs = _numpydoc_params(inspect.getdoc(cls) or "")
    params = tuple(ParamInfo(pname, _type_repr(f.rebuild_annotation()), f.get_default(call_default_factory=True),
                             docs.get(pname, f.description or "")) for pname, f in model.model_fields.items())
    summary = (inspect.getdoc(cls) or "").strip().splitlines()
    return ComponentInfo(name, cls, summary[0] if summary else "", params, model, origin)


def _by_type(ann: Any) -> Any:
    """``ann`` with its numbers taken by type and bounded (the module docstring): ``int`` and ``float`` (bare or
    ``Annotated``, alone or in a union) get :data:`NUMBER` after their bounds, an ``int`` without an upper bound
    :data:`MAX_INT_PARAMETER`, a ``bool`` strict validation."""
    import types
    import typing

    origin = typing.get_origin(ann)
    if origin in (typing.Union, types.UnionType):
        args = tuple(_by_type(a) for a in typing.get_args(ann))
        return typing.Union[args]  # noqa: UP007 (a union built at run time)
    base, meta = (typing.get_args(ann)[0], typing.get_args(ann)[1:]) if origin is typing.Annotated else (ann, ())
    if base is bool:
        return typing.Annotated[ann, pydantic.Strict()]
    if base is int:
        bounds = [c for m in meta for c in getattr(m, "metadata", [m])]
        upper = any(getattr(c, attr, None) is not None for c in bounds for attr in ("le", "lt"))
        lower = any(getattr(c, attr, None) is not None for c in bounds for attr in ("ge", "gt"))
        extra = ([] if upper else [pydantic.Field(le=MAX_INT_PARAMETER)]) + \
            ([] if lower else [pydantic.Field(ge=-MAX_INT_PARAMETER - 1)])
        return typing.Annotated[(ann, *extra, NUMBER)]
    if base is float:
        return typing.Annotated[ann, NUMBER]
    return ann


def _type_repr(ann: Any) -> str:
    """A short readable type: ``int >= 1``, ``'a' | 'b'``, ``float > 0 | None``."""
    import types
    import typing

    origin = typing.get_origin(ann)
    if origin is typing.Annotated:
        base, *meta = typing.get_args(ann)
        bounds = []
        for m in meta:
            for c in getattr(m, "metadata", [m]):
                for attr, sym in (("ge", ">="), ("gt", ">"), ("le", "<="), ("lt", "<")):
                    if getattr(c, attr, None) is not None:
                        bounds.append(f"{sym} {getattr(c, attr)}")
        return _type_repr(base) + (f" ({', '.join(bounds)})" if bounds else "")
    if origin is typing.Literal:
        return " | ".join(repr(a) for a in typing.get_args(ann))
    if origin in (typing.Union, types.UnionType):
        return " | ".join(_type_repr(a) for a in typing.get_args(ann))
    if ann is type(None):
        return "None"
    if origin is not None:
        args = ", ".join(_type_repr(a) for a in typing.get_args(ann))
        return f"{getattr(origin, '__name__', str(origin))}[{args}]"
    return getattr(ann, "__name__", repr(ann).replace("typing.", ""))


def _numpydoc_params(doc: str) -> dict[str, str]:
    """Parameter descriptions from the ``Parameters`` section of a numpydoc docstring."""
    lines = doc.splitlines()
    out: dict[str, str] = {}
    try:
        start = next(i for i, ln in enumerate(lines) if ln.strip() == "Parameters") + 2
    except StopIteration:
        return out
    names: list[str] = []
    body = lines[start:]
    for i, ln in enumerate(body):
        next_is_underline = i + 1 < len(body) and body[i + 1].strip() and set(body[i + 1].strip()) == {"-"}
        if next_is_underline:
            break  # the next section starts here
        if ln and not ln.startswith(" "):
            names = [n.strip() for n in ln.split(":")[0].split(",")]
            out.update({n: "" for n in names})
        elif ln.strip() and names:
            for n in names:
                out[n] = (out[n] + " " + ln.strip()).strip()
    return out


detectors: Registry = Registry("detector", "omnibench.detectors", "omnibench.detectors")
trackers: Registry = Registry("tracker", "omnibench.trackers", "omnibench.trackers")
metrics: Registry = Registry("metric", "omnibench.evaluation.families", "omnibench.metrics")
#: Classifiers between a detector and its trackers ([S2] Sec. III-C; ``docs/s2.md``).
classifiers: Registry = Registry("classifier", "omnibench.classifiers", "omnibench.classifiers")
