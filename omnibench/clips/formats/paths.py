"""Where the paths a clip's files name may lie: the data root, the manifest's or dataset's folder, unless allowed.

A clip manifest names its data (``path``, ``annotation``, ``frames``); an annotation names its frames (a COCO
``file_name``, a CVAT or MOT ``frames`` entry, a DETRAC sequence name, a VOC ``<path>``, a YOLO ``data.yaml``
``path`` and ``train``, a native file's ``frames``, ``labels``, ``roi`` and Parquet sidecar). Each of these is
read only when it lies under the data root ``${OMNIBENCH_DATA}``, the folder of the manifest the clip was opened
through, the dataset's own folder, or frames the caller named itself; anywhere else is refused in one line
unless the user allows it (``allow_outside: true`` in the manifest, ``--allow-outside`` of ``clips inspect`` and
``clips convert``). An allowed path outside is still said: the clip carries one warning naming it
(``docs/formats.md``, "Where a clip's paths may point").
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from omnibench.containment import escapes
from omnibench.errors import OmnibenchError

__all__ = ["DATA_ROOT", "PathRule", "data_root"]

#: The environment variable naming the data root of real clips.
DATA_ROOT = "OMNIBENCH_DATA"


def data_root() -> Path | None:
    """The data root (``$OMNIBENCH_DATA``), or None when it is unset or empty."""
    value = os.environ.get(DATA_ROOT)
    return Path(value).expanduser() if value else None


@dataclass
class PathRule:
    """Where a clip's paths may lie, and the paths outside that were allowed (module docstring).

    Parameters
    ----------
    folders : tuple of Path
        Folders the caller vouches for besides the data root: the manifest's folder, frames named on the command
        line. A reader adds the dataset's own folder when it checks a path.
    allow_outside : bool
        Read a path outside too (then :attr:`outside` lists it).
    manifest : Path or None
        The manifest the clip is opened through (how the messages say where paths may lie and how to allow one).
    outside : list of str
        The paths outside that were allowed, in the order they were met.
    """

    folders: tuple[Path, ...] = ()
    allow_outside: bool = False
    manifest: Path | None = None
    outside: list[str] = field(default_factory=list)

    def check(self, path: str | Path, where: str, base: str | Path | None = None) -> Path:
        """``path`` when it may be read; else the one-line error at ``where``.

        Parameters
        ----------
        path : str or Path
            The path as resolved from the file that names it.
        where : str
            The file (and key) that names it.
        base : str or Path, optional
            The dataset's own folder (the reader's).
        """
        path = Path(path)
        root = data_root()
        roots = [*self.folders, *([Path(base)] if base is not None else []), *([root] if root is not None else [])]
        if not escapes(path, roots):
            return path
        if self.allow_outside:
            self.outside.append(os.path.normpath(path))
            return path
        how = ("set allow_outside: true in the manifest to read it" if self.manifest is not None else
               "to read it, open the clip through a manifest with allow_outside: true, or give --allow-outside to "
               "clips inspect or clips convert")
        raise OmnibenchError(where, f"{os.path.normpath(path)} lies outside {self._places()}; refused ({how})")

    def note(self) -> str | None:
        """The warning line of the allowed paths outside (None when there is none)."""
        if not self.outside:
            return None
        more = f" and {len(self.outside) - 1} more" if len(self.outside) > 1 else ""
        how = f"allow_outside: true in {self.manifest}" if self.manifest is not None else "--allow-outside"
        return f"{self.outside[0]}{more} lie outside {self._places()}; read as allowed ({how})"

    def _places(self) -> str:
        folder = "the manifest's folder" if self.manifest is not None else "the dataset folder"
        root = "the data root ${OMNIBENCH_DATA}" if data_root() is not None else "a data root (OMNIBENCH_DATA is unset)"
        return f"{folder} and {root}"
