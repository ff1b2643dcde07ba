"""Driving Debian's headless Chromium from the tests: a page is loaded with ``--dump-dom``, and a probe script
in a copy of the page writes what it found into the DOM (``<pre id="probe-result">``), which the test reads.

A page under a Content-Security-Policy gets the probe through a nonce added to its policy in the copy; the copy
lies beside the page, so the page's relative links and images resolve as they do for the original.
``--virtual-time-budget`` lets the page run (timers, media) until the budget of virtual time is used up.

Chromium is looked for at ``/usr/bin/chromium`` and on ``PATH``. When it is missing the browser tests are
skipped, unless ``OMNIBENCH_REQUIRE_BROWSER=1`` (CI sets it: ``.ci/run`` installs the Debian packages
``chromium`` and ``chromium-driver``), when they fail.
"""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run", "--hide-scrollbars",
         "--autoplay-policy=no-user-gesture-required")
NONCE = "omnibench-probe"
RESULT = re.compile(r'<pre id="probe-result">(.*?)</pre>', re.S)


def chromium_binary() -> str:
    """The Chromium executable; skips the test when there is none (fails with ``OMNIBENCH_REQUIRE_BROWSER=1``)."""
    found = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").is_file() else None)
    if found:
        return found
    reason = "Chromium is not installed (Debian package 'chromium'; .ci/run installs it)"
    if os.environ.get("OMNIBENCH_REQUIRE_BROWSER") == "1":
        pytest.fail(f"{reason}, and OMNIBENCH_REQUIRE_BROWSER=1 requires the browser tests")
    pytest.skip(reason)


def run_chromium(binary: str, profile: Path, *args: str, timeout: float = 180) -> subprocess.CompletedProcess[str]:
    """Run Chromium with the test flags and a fresh profile folder ``profile``."""
    profile.mkdir(parents=True, exist_ok=True)
    return subprocess.run([binary, *FLAGS, f"--user-data-dir={profile}", *args], capture_output=True, text=True,
                          timeout=timeout, check=False)


def probe_copy(page: Path, script: str, name: str) -> Path:
    """A copy of ``page`` beside it, named ``name``, with ``script`` run in it (allowed by a nonce).

    ``script`` is JavaScript that calls ``report(value)`` once with what it found (any JSON value).
    """
    text = page.read_text(encoding="utf-8")
    policy = re.search(r'<meta http-equiv="Content-Security-Policy" content="([^"]*)">', text)
    if policy is not None:
        allowed = policy.group(1).replace("default-src &#x27;none&#x27;;",
                                          f"default-src &#x27;none&#x27;; script-src &#x27;nonce-{NONCE}&#x27;;")
        assert allowed != policy.group(1), "the page's policy has no default-src 'none' to extend"
        text = text.replace(policy.group(1), allowed, 1)
    probe = (f'<script nonce="{NONCE}">\nfunction report(value) {{ const pre = document.createElement("pre");\n'
             f'  pre.id = "probe-result"; pre.textContent = JSON.stringify(value); document.body.appendChild(pre); }}\n'
             f"{script}\n</script>")
    text = text.replace("</body>", probe + "</body>", 1)
    out = page.with_name(name)
    out.write_text(text, encoding="utf-8")
    return out


def probe(binary: str, page: Path, profile: Path, budget_ms: int = 5000) -> Any:
    """Load ``page`` (a :func:`probe_copy`) and return the value its probe reported.

    Raises
    ------
    AssertionError
        The probe reported nothing (Chromium's last words are in the message).
    """
    done = run_chromium(binary, profile, f"--virtual-time-budget={budget_ms}", "--dump-dom", page.as_uri())
    match = RESULT.search(done.stdout)
    assert match, f"the probe reported nothing; chromium (exit {done.returncode}) said: {done.stderr[-1500:]}"
    return json.loads(html.unescape(match.group(1)))


def screenshot(binary: str, url: str, out: Path, profile: Path, size: tuple[int, int] = (1400, 2400)) -> Path:
    """A PNG screenshot of ``url`` at ``size`` (width, height)."""
    done = run_chromium(binary, profile, f"--window-size={size[0]},{size[1]}", f"--screenshot={out}", url)
    assert out.is_file(), done.stderr[-1500:]
    return out
