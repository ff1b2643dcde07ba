"""The named choices of clips, as ``Literal`` types in a module that imports nothing.

:mod:`omnibench.clips.model` uses them (and offers them under the same names); the
command line names them without importing numpy.
"""

from __future__ import annotations

from typing import Literal

#: Frame geometry of a clip: the THETA's two fisheye images side by side, an equirectangular panorama (x wraps at
#: the width) or a plain frame.
Projection = Literal["dual_fisheye", "equirect", "perspective"]
