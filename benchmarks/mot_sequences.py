"""Seeded synthetic MOTChallenge sequences for the evaluation benchmarks.

A sequence is a folder in TrackEval's layout: ``gt/<name>/gt/gt.txt`` and ``gt/<name>/seqinfo.ini`` (no frames),
and the result file ``trackers/<tracker>/data/<name>.txt``. Ground-truth tracks move (a constant velocity folded
back at the image border) through a 1920x1080 perspective image, about :data:`OBJECTS` at a time, each living
:data:`LIFE` frames on average; the result is the ground truth perturbed: box noise of a few per cent of the box
size, misses, identity switches (a track continues under a new id) and false positives scattered over the image.
False positives come as short clutter tracks (:data:`FP_LIFE` frames, a slow drift, one id each), as a tracker's
spurious tracks do; an id per false-positive box would give tens of thousands of result ids at 1M rows, and the
reference tools' dense (ground-truth id x result id) tables would then need tens of gigabytes.
Boxes are written with two decimals, so every tool reads the same float64 values.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

SIZE = (1920, 1080)
FPS = 30
#: Mean number of annotated objects per frame.
OBJECTS = 30
#: Lifetimes of the ground-truth tracks, frames (uniform).
LIFE = (100, 500)
MISS = 0.08
SWITCH_PER_FRAME = 0.004
FP_PER_FRAME = 2.0
#: Lifetimes of the false-positive clutter tracks, frames (uniform).
FP_LIFE = (1, 15)
TRACKER = "bench"


@dataclass(frozen=True)
class Sequence:
    """One written sequence: its TrackEval roots and the omnibench paths."""

    root: Path
    name: str
    frames: int
    gt_rows: int
    result_rows: int

    @property
    def folder(self) -> Path:
        """The MOTChallenge sequence folder (``gt/gt.txt``, ``seqinfo.ini``)."""
        return self.root / "gt" / self.name

    @property
    def result(self) -> Path:
        """The tracker result file."""
        return self.root / "trackers" / TRACKER / "data" / f"{self.name}.txt"


def _fold(v: np.ndarray, span: np.ndarray) -> np.ndarray:
    """``v`` folded back into ``[0, span]`` (a triangle wave: bounces at both ends)."""
    period = 2.0 * span
    r = np.mod(v, period)
    return np.where(r > span, period - r, r)


def _rows_of(life: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One row per frame of each track: the track of each row and the row's age in the track (frames)."""
    k = np.repeat(np.arange(len(life)), life)
    return k, np.arange(len(k)) - np.repeat(np.cumsum(life) - life, life)


def _positions(k: np.ndarray, age: np.ndarray, x0: np.ndarray, y0: np.ndarray, vx: np.ndarray, vy: np.ndarray,
               w: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Top-left corners of the rows ``(k, age)``: constant velocity from ``(x0, y0)``, folded back at the border."""
    return _fold(x0[k] + vx[k] * age, SIZE[0] - w[k]), _fold(y0[k] + vy[k] * age, SIZE[1] - h[k])


def write_sequence(root: str | Path, gt_rows: int, seed: int = 0, name: str | None = None) -> Sequence:
    """Write a sequence of about ``gt_rows`` ground-truth rows under ``root`` (module docstring).

    Parameters
    ----------
    root : str or Path
        Folder that receives ``gt/`` and ``trackers/``.
    gt_rows : int
        Ground-truth rows wanted; the sequence has ``gt_rows / OBJECTS`` frames.
    seed : int
        Seed of everything random.
    name : str, optional
        Sequence name (default ``SYN-<rows>``).
    """
    rng = np.random.default_rng(seed)
    root = Path(root)
    name = name or f"SYN-{gt_rows}"
    frames = max(LIFE[1] + 1, int(round(gt_rows / OBJECTS)))
    mean_life = (LIFE[0] + LIFE[1]) / 2.0
    n_tracks = max(1, int(round(gt_rows / mean_life)))
    life = rng.integers(LIFE[0], LIFE[1] + 1, n_tracks)
    birth = (rng.random(n_tracks) * (frames - life + 1)).astype(np.int64)
    w = rng.uniform(30, 120, n_tracks)
    h = w * rng.uniform(1.8, 2.8, n_tracks)
    x0, y0 = rng.uniform(0, SIZE[0] - w), rng.uniform(0, SIZE[1] - h)
    vx, vy = rng.uniform(-4, 4, n_tracks), rng.uniform(-1, 1, n_tracks)

    k, age = _rows_of(life)
    frame = birth[k] + age
    x, y = _positions(k, age, x0, y0, vx, vy, w, h)
    gw, gh = w[k], h[k]
    order = np.lexsort((k, frame))
    frame, k, x, y, gw, gh, age = frame[order], k[order], x[order], y[order], gw[order], gh[order], age[order]
    gt_ids = k + 1

    # the result: perturbed ground truth, with misses, identity switches and false positives
    keep = rng.random(len(k)) >= MISS
    switches = rng.random(len(k)) < SWITCH_PER_FRAME
    # a track's id changes at every switch: count the switches of the track so far (rows are frame-sorted)
    by_track = np.lexsort((frame, k))
    sw = switches[by_track].astype(np.int64)
    track_start = np.r_[True, k[by_track][1:] != k[by_track][:-1]]
    run = np.cumsum(sw)
    run -= np.maximum.accumulate(np.where(track_start, run - sw, 0))
    segment = np.empty_like(run)
    segment[by_track] = run
    res_ids = gt_ids + segment * (n_tracks + 1)
    noise = rng.normal(0.0, 1.0, (len(k), 4))
    rx = x + noise[:, 0] * 0.06 * gw
    ry = y + noise[:, 1] * 0.06 * gh
    rw = gw * np.exp(noise[:, 2] * 0.06)
    rh = gh * np.exp(noise[:, 3] * 0.06)
    fp = _clutter(rng, frames, first_id=10 * (n_tracks + 1) ** 2)
    res = [np.concatenate([a[keep], b]) for a, b in zip((frame, res_ids, rx, ry, rw, rh), fp, strict=True)]
    res_order = np.lexsort((res[1], res[0]))
    res = [a[res_order] for a in res]
    rx_, ry_ = np.maximum(res[2], 0.0), np.maximum(res[3], 0.0)  # keep every result box inside the image

    seq = Sequence(root, name, frames, len(k), len(res[0]))
    (seq.folder / "gt").mkdir(parents=True, exist_ok=True)
    seq.result.parent.mkdir(parents=True, exist_ok=True)
    (seq.folder / "seqinfo.ini").write_text(
        f"[Sequence]\nname={name}\nimDir=img1\nframeRate={FPS}\nseqLength={frames}\nimWidth={SIZE[0]}\n"
        f"imHeight={SIZE[1]}\nimExt=.jpg\n")
    ones = np.ones(len(k))
    _write(seq.folder / "gt" / "gt.txt", (frame + 1, gt_ids, x, y, gw, gh, ones, ones, ones),
           "%d,%d,%.2f,%.2f,%.2f,%.2f,%d,%d,%d")
    minus = -np.ones(len(res[0]))
    _write(seq.result, (res[0] + 1, res[1], rx_, ry_, res[4], res[5], np.ones(len(res[0])), minus, minus, minus),
           "%d,%d,%.2f,%.2f,%.2f,%.2f,%d,%d,%d,%d")
    return seq


def _clutter(rng: np.random.Generator, frames: int, first_id: int) -> tuple[np.ndarray, ...]:
    """False-positive clutter tracks: about :data:`FP_PER_FRAME` boxes per frame, in tracks of :data:`FP_LIFE` frames.

    Returns the columns ``(frame, id, x, y, w, h)``; a track ending past the last frame is cut there.
    """
    mean_life = (FP_LIFE[0] + FP_LIFE[1]) / 2.0
    n = int(rng.poisson(FP_PER_FRAME * frames / mean_life))
    life = rng.integers(FP_LIFE[0], FP_LIFE[1] + 1, n)
    birth = rng.integers(0, frames, n)
    w = rng.uniform(30, 120, n)
    h = w * rng.uniform(1.8, 2.8, n)
    x0, y0 = rng.uniform(0, SIZE[0] - w), rng.uniform(0, SIZE[1] - h)
    vx, vy = rng.uniform(-2, 2, n), rng.uniform(-1, 1, n)
    k, age = _rows_of(life)
    frame = birth[k] + age
    inside = frame < frames
    k, age, frame = k[inside], age[inside], frame[inside]
    x, y = _positions(k, age, x0, y0, vx, vy, w, h)
    return frame, first_id + k, x, y, w[k], h[k]


def _write(path: Path, columns: tuple[np.ndarray, ...], fmt: str) -> None:
    table = np.column_stack([np.asarray(c, dtype=float) for c in columns])
    with path.open("w") as fh:
        for start in range(0, len(table), 200_000):
            np.savetxt(fh, table[start:start + 200_000], fmt=fmt)
