"""The browser tests' Chromium (:mod:`tests.browser.chromium`)."""

from __future__ import annotations

import pytest

from tests.browser.chromium import chromium_binary


@pytest.fixture(scope="session")
def chromium() -> str:
    """Path of the Chromium executable (the test is skipped, or fails when required, without one)."""
    return chromium_binary()
