"""The named choices of clips, as ``Literal`` types in a module that imports nothing.

:mod:`omnibench.clips.model` uses them (and offers them under the same names); the
command line names them without importing numpy.
"""

from __future__ import annotations

from typing import Literal, get_args

#: Frame geometry of a clip: the THETA's two fisheye images side by side, an equirectangular panorama (x wraps at
#: the width) or a plain frame.
Projection = Literal["dual_fisheye", "equirect", "perspective"]

#: The annotation formats omnibench reads (the reader registry, ``omnibench.clips.loader.READERS``, holds one
#: reader per name; ``tests/clips/test_format_lists.py`` keeps the two, the help texts and ``docs/formats.md`` equal).
FormatName = Literal["native", "mot", "cdnet", "coco", "cvat", "detrac", "yolo", "voc"]
FORMAT_NAMES: tuple[str, ...] = get_args(FormatName)

#: The formats ``clips convert --to`` writes (``omnibench.clips.convert.WRITERS``).
TargetName = Literal["native", "mot", "coco", "cvat", "yolo", "voc"]
TARGET_NAMES: tuple[str, ...] = get_args(TargetName)


def listed(names: tuple[str, ...]) -> str:
    """``a, b, c or d``: names for a help text or a message."""
    return names[0] if len(names) == 1 else f"{', '.join(names[:-1])} or {names[-1]}"
