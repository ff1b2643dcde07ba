"""The files and folders a clip is read from: the inputs a command that writes must never write onto
(:mod:`omnibench.outputs`; docs/guarantees.md, Outputs never replace what is not theirs)."""

from __future__ import annotations

from pathlib import Path

from omnibench.clips.loader import load_manifest
from omnibench.clips.model import Clip

__all__ = ["clip_files"]


def clip_files(clip: Clip, *given: str | Path | None) -> tuple[Path, ...]:
    """The paths ``clip`` is read from.

    Parameters
    ----------
    clip : Clip
        The opened clip.
    *given : str, Path or None
        The paths the user named for it (annotation, manifest, frames); None is skipped.

    Returns
    -------
    tuple of Path
        ``given``; for a manifest, its data path and annotation; the frames (the video or frame store,
        or each image file: other files of an image folder are not read); the folder of the label masks.
    """
    paths = [Path(p) for p in given if p is not None]
    for path in list(paths):
        if path.is_file() and path.suffix.lower() in (".yaml", ".yml"):
            manifest, data = load_manifest(path)
            paths.append(data)
            if manifest.annotation:
                paths.append(data / manifest.annotation)
    source = clip.open_frames
    files = getattr(source, "files", None)
    where = getattr(source, "path", None)
    if files is not None:
        paths.extend(Path(f) for f in files)
    elif isinstance(where, Path):
        paths.append(where)
    labels = getattr(clip.label_mask, "folder", None)
    if isinstance(labels, Path):
        paths.append(labels)
    return tuple(dict.fromkeys(paths))
