"""s3_multi ([S3] Sec. 5.4, 5.8): coasting through merges, erasing on leaving, new id on re-entry."""

from omnibench.trackers.paper_kalman import PaperKalmanTracker
from omnibench.trackers.s3_multi import S3MultiTracker
from omnibench.trackers.scenarios import MERGED, identities_survive, matched_ids, merging_stream, point_stream, run


def _merge_scene(seed):
    # two 20 x 30 px objects meet head-on at 3 px/frame each; their blobs merge for 6-7 frames
    base = point_stream({1: lambda t: (560.0 + 3 * t, 320.0), 2: lambda t: (720.0 - 3 * t, 324.0)}, 50,
                        noise_px=0.5, box_px=(20, 30), seed=seed)
    frames = merging_stream(list(base), 1280)
    merged = [t for t, f in enumerate(frames) if MERGED in f.object_ids]
    return frames, merged[0], merged[-1]


def test_merging_stream_merges_overlapping_blobs():
    frames, first, last = _merge_scene(0)
    assert 6 <= last - first + 1 <= 7
    assert all(len(f.output.detections) == 1 for f in frames[first:last + 1])
    assert all(len(f.output.detections) == 2 for f in frames[:first] + frames[last + 1:])


def test_overlapping_tracks_coast_through_a_merge_and_keep_their_ids():
    kept = 0
    for seed in range(20):
        frames, first, last = _merge_scene(seed)
        states = run(S3MultiTracker(max_coast=3), frames)  # the merge outlasts max_coast
        kept += identities_survive(frames, states, before=first - 1, after=last + 1)
        assert states[:2] == [[], []]  # tentative until the third association (n_init = 3)
        assert all(sorted(s.track_id for s in f) == [1, 2] for f in states[2:])  # no id for the merged blob
        # both coast while the blobs are merged (in the last merged frame the blob may already be taken by one)
        assert all(s.detection_index is None for f in states[first:last] for s in f)
    assert kept >= 19


def test_without_the_merge_rule_the_paper_tracker_loses_an_identity():
    frames, first, last = _merge_scene(0)
    states = run(PaperKalmanTracker(), frames)
    assert not identities_survive(frames, states, before=first - 1, after=last + 1)


def test_leaving_the_image_erases_the_track_and_re_entry_gets_a_new_id():
    # perspective image: the object leaves at the right edge (last seen at frame 7) and comes back there at frame 20
    frames = list(point_stream({1: lambda t: (1250.0 + 4 * t, 300.0) if t < 8 else (
        1276.0 - 4 * (t - 20), 300.0) if t >= 20 else None}, 35, periodic=False, box_px=(20, 20)))
    states = run(S3MultiTracker(), frames)
    alive = [[s.track_id for s in f] for f in states]
    assert alive[:7] == [[], []] + [[1]] * 5  # reported from its third association (n_init = 3)
    gone = next(t for t in range(7, 20) if not alive[t])
    assert gone <= 9  # erased as soon as the prediction leaves the image, not after max_coast
    ids = matched_ids(frames, states)
    assert {ids[t][1] for t in range(22, 35)} == {2}  # confirmed at its third detection
