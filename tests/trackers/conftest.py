"""Shared fixtures of the tracker tests: every registered tracker, built with its defaults."""

import pytest

from omnibench import registry
from omnibench.clips.model import ClipInfo

TRACKERS = ("paper_kalman", "sort", "s3_multi")


@pytest.fixture(params=TRACKERS)
def tracker_name(request):
    """Name of each built-in tracker in turn."""
    return request.param


@pytest.fixture
def make_tracker(tracker_name):
    """Factory: a fresh, reset tracker of the current kind (``make_tracker(**params)``)."""

    def make(**params):
        tracker = registry.trackers.create(tracker_name, params)
        tracker.reset(clip_info())
        return tracker

    return make


@pytest.fixture
def info():
    """The description of a 1280 x 640 ERP clip."""
    return clip_info()


def clip_info(size=(1280, 640), projection="equirect"):
    """A minimal clip description."""
    return ClipInfo(clip_id="synthetic", fps=30.0, frame_size=size, num_frames=100, projection=projection)
