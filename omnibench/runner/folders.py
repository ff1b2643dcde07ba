"""The folders a run writes: the cache, checked before anything else, and the run directory it creates.

Both are refused in one line naming the path when the system will not let omnibench write
there (``docs/guarantees.md``, section 8): the cache before the run directory exists, the
run directory as it is made. A run that fails before it placed its first job removes what it
created of its run directory (never a folder that was there before, nor anything in it).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from contextlib import suppress
from dataclasses import dataclass
from pathlib import Path

from omnibench import rundir, storage
from omnibench.errors import StorageError, os_error

#: The folders of the cache (synthetic clips, finished jobs).
CACHE_FOLDERS = ("clips", "jobs")
#: Said after a refusal of the cache, so the user knows which setting names the place.
CACHE_NOTE = "the cache; set OMNIBENCH_CACHE to another folder"


def open_cache(root: Path) -> Path:
    """``root`` with its folders made and writable, else the StorageError naming the path that refused.

    A file where a folder belongs, a folder that refuses new files, a read-only file system: each is one
    line before the run directory exists (an empty probe file is made and removed in each folder; a full
    disk shows when the first job writes).
    """
    for name in CACHE_FOLDERS:
        folder = Path(root) / name
        try:
            storage.make_folder(folder)
            try:
                fd, probe = tempfile.mkstemp(prefix=".probe-", dir=folder)
            except OSError as exc:
                raise os_error(exc, folder, kind=StorageError) from None
        except StorageError as exc:
            raise StorageError(exc.where, f"{exc.what} ({CACHE_NOTE})") from None
        os.close(fd)
        with suppress(OSError):
            os.unlink(probe)
    return Path(root)


@dataclass(frozen=True)
class RunFolder:
    """A run directory and what this run created of it.

    Parameters
    ----------
    path : Path
        The run directory.
    created : Path or None
        The topmost folder this run created (the run directory or one of its parents); None when the run
        directory was there before.
    kept : frozenset of str
        The names that were in the run directory before (an empty ``--run-dir`` holds none; a resumed run
        holds its own).
    """

    path: Path
    created: Path | None
    kept: frozenset[str]

    @classmethod
    def make(cls, path: Path) -> RunFolder:
        """Create ``path`` (and its parents) for a run; a refusal is the StorageError naming the path."""
        path = Path(path)
        missing = [p for p in (path, *path.parents) if not p.exists()]
        kept = frozenset(os.listdir(path)) if path.is_dir() else frozenset()
        storage.make_folder(path)
        return cls(path, missing[-1] if missing else None, kept)

    @property
    def resumed(self) -> bool:
        """True when the folder held a run before (``--resume``): never removed."""
        return rundir.MANIFEST in self.kept

    def has_jobs(self) -> bool:
        """True once a finished job has been placed in the run directory."""
        jobs = self.path / rundir.JOBS_DIR
        return jobs.is_dir() and any(not p.name.startswith(".") for p in jobs.iterdir())

    def discard(self) -> bool:
        """Remove what this run created when it placed no job yet; True when it did (nothing is left to resume)."""
        if self.resumed or self.has_jobs():
            return False
        if self.created is not None:
            shutil.rmtree(self.path, ignore_errors=True)
            for folder in (self.path, *self.path.parents):  # the parents it made, while they are empty
                if folder == self.created.parent:
                    break
                with suppress(OSError):
                    folder.rmdir()
            return True
        for name in set(os.listdir(self.path)) - self.kept:
            target = self.path / name
            if target.is_dir() and not target.is_symlink():
                shutil.rmtree(target, ignore_errors=True)
            else:
                with suppress(OSError):
                    target.unlink()
        return True

