"""Tracking metrics scored block by block equal the frame-by-frame rules, bit for bit (``tracking.py``).

``track_metrics`` takes the frames where no two pairs compete as arrays (``ClearAccumulator.update_unique``, the
matches as the valid pairs) and HOTA from flat sparse frames stacked by shape (``hota_sparse``); the other frames go
through ``match_frame`` and ``ClearAccumulator.update`` one by one. Each test compares the fast path with the
frame-by-frame one on scenes with competing pairs, ignored objects, repeated ids and empty frames.
"""

from __future__ import annotations

import functools
from dataclasses import fields

import numpy as np
import pandas as pd
import pytest

from omnibench.evaluation import tracking as tracking_mod
from omnibench.evaluation.clear import ClearAccumulator
from omnibench.evaluation.families.tracking import Tracking
from omnibench.evaluation.hota import ALPHAS, HotaFrame, SparseFrames, hota_sequence, hota_sparse
from omnibench.evaluation.lsap import linear_sum_assignment
from omnibench.evaluation.matching import FramePairs, MatchRule

_EPS = np.finfo(float).eps
WIDTH = 600.0


def _scene(seed: int, frames: int = 120) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Ground truth and tracks crowded enough that pairs compete in many frames (seeded)."""
    rng = np.random.default_rng(seed)
    objects = 14
    x0, y0 = rng.uniform(0, WIDTH, objects), rng.uniform(0, 200, objects)
    vx = rng.uniform(-3, 3, objects)
    w, h = rng.uniform(20, 60, objects), rng.uniform(40, 90, objects)
    f = np.repeat(np.arange(frames), objects)
    k = np.tile(np.arange(objects), frames)
    alive = rng.random(len(f)) > 0.1
    f, k = f[alive], k[alive]
    gx = np.mod(x0[k] + vx[k] * f, WIDTH)
    ignore = rng.random(len(f)) < 0.03
    gt = pd.DataFrame({"frame": f, "track_id": k + 1, "x": gx, "y": y0[k], "w": w[k], "h": h[k], "ignore": ignore,
                       "ignore_rule": rng.choice(["region", "match", "none"], len(f)), "angle_deg": 0.0})
    keep = rng.random(len(f)) > 0.12
    tid = k[keep] + 1 + 50 * (f[keep] // 40)  # identity switches every 40 frames
    tid = np.where(rng.random(keep.sum()) < 0.02, tid + 1, tid)  # some repeated ids within a frame
    noise = rng.normal(0, 3, (keep.sum(), 2))
    n_fp = frames * 3
    tf = np.concatenate([f[keep], rng.integers(0, frames + 5, n_fp)])
    tx = np.concatenate([gx[keep] + noise[:, 0], rng.uniform(0, WIDTH, n_fp)])
    ty = np.concatenate([y0[k[keep]] + noise[:, 1], rng.uniform(0, 200, n_fp)])
    tw = np.concatenate([w[k[keep]], rng.uniform(20, 60, n_fp)])
    th = np.concatenate([h[k[keep]], rng.uniform(40, 90, n_fp)])
    tids = np.concatenate([tid, 1000 + rng.integers(0, 40, n_fp)])
    order = np.lexsort((tids, tf))
    tracks = pd.DataFrame({"frame": tf, "track_id": tids, "x": tx, "y": ty, "w": tw, "h": th}).iloc[order]
    tracks = tracks.assign(est_x=tracks["x"] + tracks["w"] / 2, est_y=tracks["y"] + tracks["h"] / 2,
                           pred_x=np.nan, pred_y=np.nan, det=-1).reset_index(drop=True)
    return gt.sort_values(["frame", "track_id"], kind="stable").reset_index(drop=True), tracks


def _metrics(gt: pd.DataFrame, tracks: pd.DataFrame, rule: str, *, annotated_only: bool = False):
    detections = pd.DataFrame({"frame": [0], "det": [0], "cx": [0.0], "cy": [0.0]})
    det_matches = pd.DataFrame({"frame": [0], "det": [0], "object": [-1], "status": ["fp"]})
    frames = (0, int(max(gt["frame"].max(), tracks["frame"].max())) + 1)
    return tracking_mod.track_metrics(gt, tracks, detections, det_matches, MatchRule(rule), WIDTH, frames,
                                      scorer=Tracking(matching=rule), annotated_only=annotated_only)


def _assert_same(a: tracking_mod.TrackingCounts, b: tracking_mod.TrackingCounts) -> None:
    assert a.clear == b.clear  # dataclass equality: every count and the distance sum exactly
    for f in fields(a.hota):
        np.testing.assert_array_equal(getattr(a.hota, f.name), getattr(b.hota, f.name), err_msg=f.name)
    assert (a.position_sum_px, a.position_pairs, a.dropped_predictions) == (
        b.position_sum_px, b.position_pairs, b.dropped_predictions)


@pytest.mark.parametrize("rule", ["iou", "centre_in_box", "centre_distance"])
@pytest.mark.parametrize("block_pairs", [40, 5000, 10**9])
def test_block_path_equals_the_frame_by_frame_path(monkeypatch, rule, block_pairs):
    gt, tracks = _scene(3)
    monkeypatch.setattr(tracking_mod, "FramePairs", functools.partial(FramePairs, block_pairs=block_pairs))
    fast = _metrics(gt, tracks, rule)
    plain_frames = tracking_mod._plain_frames
    seen = []

    def spy(*args, **kwargs):
        plain = plain_frames(*args, **kwargs)
        seen.append(plain)
        return plain

    monkeypatch.setattr(tracking_mod, "_plain_frames", spy)
    _assert_same(_metrics(gt, tracks, rule), fast)
    plain = np.concatenate(seen)
    assert plain.any() and not plain.all()  # the scene has frames of both kinds
    # every frame by the frame-by-frame rules: none plain, none scored whole from the block's arrays
    monkeypatch.setattr(tracking_mod, "_plain_frames", lambda block, *a: np.zeros(len(block.frames), dtype=bool))
    monkeypatch.setattr(tracking_mod, "_with_ignored", lambda block, *a: np.ones(len(block.frames), dtype=bool))
    slow = _metrics(gt, tracks, rule)
    _assert_same(fast, slow)
    assert fast.clear.idsw > 0 and fast.clear.fp > 0 and fast.clear.matches > 0


def test_annotated_only_scores_every_frame_by_the_frame_rules(monkeypatch):
    gt, tracks = _scene(4)
    got = _metrics(gt, tracks, "iou", annotated_only=True)
    assert got.annotated_only and got.dropped_predictions > 0
    monkeypatch.setattr(tracking_mod, "_plain_frames", lambda block, *a: np.zeros(len(block.frames), dtype=bool))
    _assert_same(got, _metrics(gt, tracks, "iou", annotated_only=True))


def test_update_unique_equals_update_frame_by_frame():
    rng = np.random.default_rng(7)
    by_frame, by_run = ClearAccumulator(True), ClearAccumulator(True)
    pending: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    def flush():
        if not pending:
            return
        gid = np.concatenate([p[0] for p in pending])
        starts = np.cumsum([0] + [len(p[0]) for p in pending])
        pf, pr, pt, pd_ = [], [], [], []
        for i, (_, t, d) in enumerate(pending):
            r, c = np.nonzero(np.isfinite(d))
            pf.append(np.full(len(r), i))
            pr.append(r + starts[i])
            pt.append(t[c])
            pd_.append(d[r, c])
        by_run.update_unique(gid, sum(len(p[1]) for p in pending), *(np.concatenate(x) for x in (pf, pr, pt, pd_)))
        pending.clear()

    for frame in range(400):
        gid = rng.choice(12, int(rng.integers(0, 9)), replace=False) + 1
        # an object mostly keeps its track (id + 100), now and then takes another (a switch)
        own = np.where(rng.random(len(gid)) < 0.85, gid + 100, rng.choice(30, len(gid)) + 200)
        tid = np.unique(np.concatenate([own, rng.choice(30, int(rng.integers(0, 3))) + 300]))
        d = np.full((len(gid), len(tid)), np.nan)
        cols = np.searchsorted(tid, own)
        rows = np.flatnonzero((rng.random(len(gid)) < 0.9) & ~np.r_[False, cols[1:] == cols[:-1]])
        d[rows, cols[rows]] = rng.random(len(rows))  # no row or column with two finite pairs
        by_frame.update(frame, gid, tid, d)
        if rng.random() < 0.2:  # now and then a frame added on its own between runs
            flush()
            by_run.update(frame, gid, tid, d)
        else:
            pending.append((gid, tid, d))
    flush()
    a, b = by_frame.counts(), by_run.counts()
    assert a == b  # the distance sum too, bit for bit: added in the order update adds them
    assert a.idsw > 0 and a.matches > 0 and a.distance_sum > 0


def _dense_hota(frames: list[HotaFrame]):
    """The frame-by-frame HOTA rules on dense matrices (module docstring of ``hota.py``), as a reference."""
    gt_values = np.unique(np.concatenate([f.gt_ids for f in frames]))
    tr_values = np.unique(np.concatenate([f.tracker_ids for f in frames]))
    g_idx = [np.searchsorted(gt_values, f.gt_ids) for f in frames]
    t_idx = [np.searchsorted(tr_values, f.tracker_ids) for f in frames]
    gc = np.bincount(np.concatenate(g_idx), minlength=len(gt_values)).astype(float)
    tc = np.bincount(np.concatenate(t_idx), minlength=len(tr_values)).astype(float)
    potential = np.zeros((len(gt_values), len(tr_values)))
    for f, g, t in zip(frames, g_idx, t_idx, strict=True):
        s = f.similarity
        if s.size:
            denom = s.sum(0)[None, :] + s.sum(1)[:, None] - s
            i, j = np.nonzero((denom > _EPS) & (s > 0))
            np.add.at(potential, (g[i], t[j]), s[i, j] / denom[i, j])
    align = potential / (gc[:, None] + tc[None, :] - potential)
    tp, fn, fp, loc = (np.zeros(len(ALPHAS)) for _ in range(4))
    matches = np.zeros((len(ALPHAS), len(gt_values), len(tr_values)))
    for f, g, t in zip(frames, g_idx, t_idx, strict=True):
        s = f.similarity
        if not s.size:
            fp += len(t)
            fn += len(g)
            continue
        rows, cols = linear_sum_assignment(-(align[np.ix_(g, t)] * s))
        ok = s[rows, cols][None, :] >= ALPHAS[:, None] - _EPS
        tp += ok.sum(1)
        fn += len(g) - ok.sum(1)
        fp += len(t) - ok.sum(1)
        loc += (ok * s[rows, cols][None, :]).sum(1)
        for a in range(len(ALPHAS)):
            np.add.at(matches[a], (g[rows[ok[a]]], t[cols[ok[a]]]), 1)
    ass_a = np.array([(m * m / np.maximum(1, gc[:, None] + tc[None, :] - m)).sum() for m in matches])
    return tp, fn, fp, ass_a / np.maximum(1.0, tp), np.maximum(1e-10, loc) / np.maximum(1e-10, tp)


@pytest.mark.parametrize("seed", range(4))
def test_hota_sparse_matches_the_dense_rules(seed):
    rng = np.random.default_rng(seed)
    frames = []
    for _ in range(600):
        n, m = int(rng.integers(0, 12)), int(rng.integers(0, 12))
        s = rng.random((n, m)) * (rng.random((n, m)) < 0.35)
        frames.append(HotaFrame(rng.choice(25, n, replace=False), rng.choice(40, m, replace=False), s))
    got = hota_sequence(frames)
    tp, fn, fp, ass_a, loc_a = _dense_hota(frames)
    np.testing.assert_array_equal(got.tp, tp)
    np.testing.assert_array_equal(got.fn, fn)
    np.testing.assert_array_equal(got.fp, fp)
    np.testing.assert_allclose(got.ass_a, ass_a, rtol=1e-12, atol=0)  # pair sums in another order
    np.testing.assert_array_equal(got.loc_a, loc_a)  # summed frame after frame, as the reference
    assert got.tp.sum() > 0


def test_sparse_frames_round_trip_hota_frames():
    rng = np.random.default_rng(1)
    frames = [HotaFrame(np.arange(n), np.arange(m) + 10, rng.random((n, m)) * (rng.random((n, m)) < 0.5))
              for n, m in ((3, 4), (0, 2), (5, 0), (0, 0), (6, 6))]
    flat = SparseFrames.of(frames)
    assert flat.gt_offsets.tolist() == [0, 3, 3, 8, 8, 14]
    assert flat.tracker_offsets.tolist() == [0, 4, 6, 6, 6, 12]
    for k, f in enumerate(frames):
        dense = np.zeros((len(f.gt_ids), len(f.tracker_ids)))
        sl = slice(flat.entry_offsets[k], flat.entry_offsets[k + 1])
        dense[flat.rows[sl], flat.cols[sl]] = flat.values[sl]
        np.testing.assert_array_equal(dense, f.similarity)
    empty = hota_sparse(SparseFrames.of([HotaFrame(np.arange(3), np.empty(0, int), np.empty((3, 0)))]))
    assert empty.fn.tolist() == [3.0] * len(ALPHAS) and not empty.tp.any()
