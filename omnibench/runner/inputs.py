"""Fingerprints of a real clip's input files: part of the identity of its jobs (``docs/guarantees.md``,
"A changed input is noticed").

The identity of a job covers the clip it reads (:mod:`omnibench.runner.plan`). For a real clip that is the
content of every file the clip is read from (:attr:`omnibench.clips.model.Clip.inputs`: the manifest, the
annotation files, the video or every frame image, label and ROI images), so an edited input gives the clip's jobs
new identities and they are computed again; the run names the input that changed, in one line per clip.

Hashing every input in full on every run would read the whole dataset each time. The SHA-256 of a file is
therefore computed once and kept in the cache (``$OMNIBENCH_CACHE/inputs/``, one record per clip of a config)
with the file's size, modification and status-change times (``st_mtime_ns``, ``st_ctime_ns``) and a hash of
sampled blocks (:data:`SAMPLE_BLOCK` bytes at the start, the middle and the end; the whole of a small file). A
later run reuses the kept hash only when all four are unchanged, and hashes the file in full otherwise. Any edit
moves the modification time; setting it back (``touch -d``, ``os.utime``) moves the status-change time, which no
ordinary call sets back; the sampled blocks are a further check for file systems that keep no status-change time.
A file changed less than :data:`SETTLE_NS` before it was hashed may change again within the same clock tick
without moving its times: its kept hash is not reused. The record also keeps what the inputs were, so a changed
input can be named. Synthetic clips are keyed by their generation request instead (:func:`omnibench.runner.plan.clip_refs`).
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from omnibench import storage
from omnibench.clips.model import ClipInput
from omnibench.errors import OmnibenchError
from omnibench.runner.plan import ClipRef, digest

#: Version of the record layout; a record of another version is not read.
RECORD_VERSION = 1
#: Bytes of each sampled block (a file up to three blocks long is sampled whole).
SAMPLE_BLOCK = 4096
#: A file whose times are this close to the moment it was hashed (nanoseconds) is hashed again on the next run.
SETTLE_NS = 2_000_000_000
_CHUNK = 1 << 20


@dataclass(frozen=True)
class InputPrint:
    """The fingerprint of one input file.

    Parameters
    ----------
    role : str
        What the file holds (:class:`omnibench.clips.model.ClipInput`).
    name : str
        The file relative to the clip's folder (POSIX separators; absolute when the inputs share no folder but
        the root); with the role and the hash it makes the clip's identity.
    path : str
        The absolute path, where the next run looks for the kept hash.
    size : int
        Bytes; -1 when the file is missing (the job that reads it then fails naming it).
    mtime_ns, ctime_ns : int
        Modification and status-change times.
    sample : str
        Hash of the sampled blocks.
    sha256 : str
        SHA-256 of the whole file ("" when missing).
    settled : bool
        The times were older than :data:`SETTLE_NS` when the file was hashed (only then is the hash reused).
    """

    role: str
    name: str
    path: str
    size: int
    mtime_ns: int
    ctime_ns: int
    sample: str
    sha256: str
    settled: bool


@dataclass(frozen=True)
class InputCheck:
    """What :func:`check_inputs` found.

    Parameters
    ----------
    identity : str
        The clip's content key: a digest of the role, name and SHA-256 of each input.
    change : str or None
        Which inputs changed since the record kept by the last run of this clip, one line; None when none did
        or there is no record.
    hashed_bytes : int
        Bytes hashed in full by this check (0 when every kept hash was reused).
    """

    identity: str
    change: str | None
    hashed_bytes: int


def check_inputs(inputs: Sequence[ClipInput], record: Path) -> InputCheck:
    """Fingerprint ``inputs`` against the ``record`` of the last run, and keep the new fingerprints there.

    Parameters
    ----------
    inputs : sequence of ClipInput
        The clip's input files.
    record : Path
        The record file of this clip (``$OMNIBENCH_CACHE/inputs/<key>.json``); missing on the first run.

    Raises
    ------
    OmnibenchError
        When an input exists but cannot be read, or the record cannot be written (naming the file).
    """
    old_identity, kept = _read_record(record)
    paths = [os.path.abspath(item.path) for item in inputs]
    names = _names(paths, [item.role for item in inputs])
    prints, hashed = [], 0
    for item, path, name in zip(inputs, paths, names, strict=True):
        entry, n = _fingerprint(item.role, path, name, kept)
        prints.append(entry)
        hashed += n
    identity = digest([[p.role, p.name, p.sha256] for p in prints])
    change = None
    if old_identity is not None and old_identity != identity:
        change = describe_change(list(kept.values()), prints)
    if old_identity != identity or any(kept.get(p.path) != p for p in prints):
        _write_record(record, identity, prints)
    return InputCheck(identity, change, hashed)


def keyed_ref(ref: ClipRef, inputs: Sequence[ClipInput], store: Path) -> tuple[ClipRef, str | None]:
    """``ref`` keyed by the fingerprints of its clip's ``inputs`` (:func:`check_inputs`, with its record in
    ``store``), and the line saying which inputs changed; a synthetic clip's ref as it is (keyed by its request).
    """
    if ref.kind == "synthetic":
        return ref, None
    check = check_inputs(inputs, record_path(store, ref.clip_id, ref.kind, ref.path, ref.format))
    return replace(ref, key=check.identity), check.change


def describe_change(old: Sequence[InputPrint], new: Sequence[InputPrint]) -> str:
    """What changed from ``old`` to ``new``: each kind of change once, naming its first file
    (``annotation gt/gt.txt changed``, ``12 frame images changed (first img1/000001.jpg)``)."""
    before = {(p.role, p.name): p.sha256 for p in old}
    after = {(p.role, p.name): p.sha256 for p in new}
    groups: dict[tuple[str, str], list[str]] = {}
    for key, sha in after.items():
        if key not in before:
            groups.setdefault((key[0], "added"), []).append(key[1])
        elif before[key] != sha:
            groups.setdefault((key[0], "changed" if sha else "removed"), []).append(key[1])
    for key in before:
        if key not in after:
            groups.setdefault((key[0], "removed"), []).append(key[1])
    parts = []
    for (role, verb), names in groups.items():
        if len(names) == 1:
            parts.append(f"{role} {names[0]} {verb}")
        else:
            parts.append(f"{len(names)} {role}s {verb} (first {names[0]})")
    return ", ".join(parts[:3]) + (f" and {len(parts) - 3} more changes" if len(parts) > 3 else "")


def record_path(store: Path, clip_id: str, kind: str, path: str, format: str | None) -> Path:
    """The record file of one clip of a config: by its id and where and how it is read."""
    key = digest({"clip": clip_id, "kind": kind, "path": os.path.abspath(path), "format": format})
    return store / f"{key[:24]}.json"


def _fingerprint(role: str, path: str, name: str, kept: dict[str, InputPrint]) -> tuple[InputPrint, int]:
    """The fingerprint of the file at the absolute ``path`` and the bytes hashed in full for it."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return InputPrint(role, name, path, -1, 0, 0, "", "", False), 0
    except OSError as exc:
        raise OmnibenchError(path, f"cannot read this {role} ({exc.strerror or exc})") from None
    try:
        with open(path, "rb") as fh:
            sample = _sample(fh, st.st_size)
            settled = time.time_ns() - max(st.st_mtime_ns, st.st_ctime_ns) > SETTLE_NS
            previous = kept.get(path)
            if previous is not None and previous.sha256 and previous.settled and \
                    (previous.size, previous.mtime_ns, previous.ctime_ns, previous.sample) == \
                    (st.st_size, st.st_mtime_ns, st.st_ctime_ns, sample):
                sha256, hashed = previous.sha256, 0
            else:
                fh.seek(0)
                h = hashlib.sha256()
                while chunk := fh.read(_CHUNK):
                    h.update(chunk)
                sha256, hashed = h.hexdigest(), st.st_size
    except OSError as exc:
        raise OmnibenchError(path, f"cannot read this {role} ({exc.strerror or exc})") from None
    return InputPrint(role, name, path, st.st_size, st.st_mtime_ns, st.st_ctime_ns, sample, sha256, settled), hashed


def _sample(fh: Any, size: int) -> str:
    """Hash of the first, middle and last :data:`SAMPLE_BLOCK` bytes of an open file (all of a small one)."""
    h = hashlib.blake2b(digest_size=16)
    h.update(str(size).encode())
    if size <= 3 * SAMPLE_BLOCK:
        h.update(fh.read())
        return h.hexdigest()
    for offset in (0, (size - SAMPLE_BLOCK) // 2, size - SAMPLE_BLOCK):
        fh.seek(offset)
        h.update(fh.read(SAMPLE_BLOCK))
    return h.hexdigest()


def _names(paths: list[str], roles: list[str]) -> list[str]:
    """Each absolute path relative to the folder shared by the inputs other than manifests, POSIX separators (a
    manifest by its file name; every path whole when that folder is the root)."""
    folders = {os.path.dirname(p) for p, role in zip(paths, roles, strict=True) if role != "manifest"}
    base = os.path.commonpath(sorted(folders)) if folders else ""
    cut = len(base.rstrip(os.sep)) + 1 if base and os.path.dirname(base) != base else 0
    return [os.path.basename(p) if role == "manifest" else p[cut:].replace(os.sep, "/")
            for p, role in zip(paths, roles, strict=True)]


def _read_record(record: Path) -> tuple[str | None, dict[str, InputPrint]]:
    """The identity and the fingerprints (by absolute path) kept in ``record``; nothing when it is missing or
    unreadable (the inputs are then hashed in full and the record written again)."""
    if not record.is_file():
        return None, {}
    try:
        doc = storage.read_json(record, "input fingerprints")
        if doc.get("version") != RECORD_VERSION:
            return None, {}
        prints = [InputPrint(**entry) for entry in doc["files"]]
        return str(doc["identity"]), {p.path: p for p in prints}
    except (OmnibenchError, AttributeError, KeyError, TypeError):
        return None, {}


def _write_record(record: Path, identity: str, prints: list[InputPrint]) -> None:
    try:
        record.parent.mkdir(parents=True, exist_ok=True)
        doc = {"version": RECORD_VERSION, "identity": identity, "files": [asdict(p) for p in prints]}
        storage.write_text(record, json.dumps(doc, separators=(",", ":")) + "\n")
    except OSError as exc:
        raise OmnibenchError(str(record), f"cannot keep the input fingerprints ({exc.strerror or exc})") from None
