"""Parameters declared once and shared by a family of components (detectors, Kalman trackers).

The registry reads a component's parameters from its ``__init__`` signature, type hints
and numpydoc docstring. A family that shares parameters declares them once, on a
*provider* (a function or ``__init__`` with typed keyword parameters and defaults) and
in one numpydoc block; :func:`share_parameters` gives each member's ``__init__`` the flat
signature "own parameters, then the shared ones" and appends the block to its docstring.
The member's ``__init__`` takes its own parameters and hands the shared ones on through a
``**`` catch-all.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import get_type_hints

_MARKER = "    Parameters\n    ----------\n"


def share_parameters(cls: type, provider: Callable[..., object], doc: str, pass_on: str) -> type:
    """Give ``cls.__init__`` the signature, type hints and docstring entries of ``provider``'s parameters.

    Parameters
    ----------
    cls : type
        The component class; its docstring must have a numpydoc ``Parameters`` section and
        its ``__init__`` a ``**`` parameter.
    provider : callable
        Declares the shared parameters (typed, with defaults); a ``self`` parameter is skipped.
    doc : str
        numpydoc entries of the shared parameters (unindented), appended to the class docstring.
    pass_on : str
        Name of the ``**`` parameter, used in the error message (``"common"``, ``"noise"``).

    Returns
    -------
    type
        ``cls``, modified in place.

    Raises
    ------
    TypeError
        If the docstring has no ``Parameters`` section or ``__init__`` has no ``**`` parameter.
    """
    text = cls.__doc__ or ""
    if _MARKER not in text:
        raise TypeError(f"{cls.__name__} docstring needs a numpydoc Parameters section")
    init = cls.__dict__.get("__init__")
    own = inspect.signature(init) if init is not None else None
    if own is None or not any(p.kind is p.VAR_KEYWORD for p in own.parameters.values()):
        raise TypeError(f"{cls.__name__}.__init__ must take its own parameters and pass **{pass_on} on")
    head, tail = text.split(_MARKER, 1)
    shared_doc = "".join(f"    {line}\n" if line else "\n" for line in doc.splitlines())
    cls.__doc__ = head + _MARKER + tail.rstrip() + "\n" + shared_doc
    shared = [p.replace(kind=p.KEYWORD_ONLY) for name, p in inspect.signature(provider).parameters.items()
              if name != "self"]
    mine = [p for p in own.parameters.values() if p.kind is not p.VAR_KEYWORD]
    init.__signature__ = own.replace(parameters=mine + shared)
    hints = get_type_hints(provider, include_extras=True)
    init.__annotations__ = {**init.__annotations__, **{p.name: hints[p.name] for p in shared}}
    return cls
