"""report.html in a real browser (Debian's chromium, headless): images load, no console errors, FP table, screenshot.

The set-up installs chromium with apt when it is missing and the user is root; otherwise
the test is skipped with that reason. The page is opened from a test copy that carries
one probe script (allowed by a nonce added to the page's Content-Security-Policy); the
probe writes its findings into the DOM, which ``--dump-dom`` returns.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import cv2
import numpy as np
import pytest

from omnibench.reporting.html_page import CSP
from omnibench.reporting.report import build_report

pytestmark = pytest.mark.browser

NONCE = "omnibench-probe"
PROBE = f"""<script nonce="{NONCE}">
window.__errors = [];
window.addEventListener("error", e => window.__errors.push(String(e.message || (e.target && e.target.outerHTML))), true);
const originalError = console.error;
console.error = function (...args) {{ window.__errors.push(args.join(" ")); originalError.apply(console, args); }};
window.addEventListener("load", () => {{
  const images = Array.from(document.images);
  const result = {{
    images: images.length,
    broken: images.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.alt),
    errors: window.__errors,
    fpRows: document.querySelectorAll("#fp-table tbody tr").length,
    fpMethods: Array.from(document.querySelectorAll("#fp-table tbody tr td:first-child")).map(td => td.textContent),
    height: document.documentElement.scrollHeight,
  }};
  const pre = document.createElement("pre");
  pre.id = "probe-result";
  pre.textContent = JSON.stringify(result);
  document.body.appendChild(pre);
}});
</script>"""
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", "--no-first-run", "--hide-scrollbars", "--enable-logging=stderr", "--v=0"]


@pytest.fixture(scope="session")
def chromium() -> str:
    """Path of Debian's chromium, installed with apt when missing and running as root."""
    found = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
    if found:
        return found
    if os.geteuid() != 0:
        pytest.skip("chromium is not installed and the tests do not run as root, so it cannot be installed with apt "
                    "(install the Debian package 'chromium' to run the browser test)")
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    for cmd in (["apt-get", "update"], ["apt-get", "install", "-y", "--no-install-recommends", "chromium"]):
        done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=1200)
        if done.returncode != 0:
            pytest.fail(f"{' '.join(cmd)} failed: {done.stderr.strip().splitlines()[-1:]}")
    found = shutil.which("chromium")
    if not found:
        pytest.fail("apt installed chromium but no 'chromium' command is on PATH")
    return found


def _probe_copy(report: Path, folder: Path) -> Path:
    html = report.read_text(encoding="utf-8")
    csp_attr = CSP.replace("'", "&#x27;")
    assert csp_attr in html
    html = html.replace(csp_attr, csp_attr.replace("default-src &#x27;none&#x27;;",
                                                   f"default-src &#x27;none&#x27;; script-src &#x27;nonce-{NONCE}&#x27;;"))
    html = html.replace("<head>", "<head>" + PROBE, 1)
    page = folder / "probe.html"
    page.write_text(html, encoding="utf-8")
    return page


def _chromium(binary: str, profile: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([binary, *FLAGS, f"--user-data-dir={profile}", *args], capture_output=True, text=True,
                          timeout=180)


@pytest.mark.slow
def test_report_in_headless_chromium(chromium, scene_run, tmp_path):
    build_report(scene_run, ["html"])
    report = scene_run / "report.html"
    expected_images = report.read_text(encoding="utf-8").count("<img ")
    page = _probe_copy(report, tmp_path)
    done = _chromium(chromium, tmp_path / "profile", "--dump-dom", page.as_uri())
    match = re.search(r'<pre id="probe-result">(.*?)</pre>', done.stdout, re.S)
    assert match, f"probe did not report; chromium said: {done.stderr[-2000:]}"
    result = json.loads(match.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    assert result["images"] == expected_images >= 7
    assert result["broken"] == []
    assert result["errors"] == []
    console = [line for line in done.stderr.splitlines() if ":CONSOLE" in line]
    assert console == [], console
    metrics = json.loads((scene_run / "metrics.json").read_text())["methods"]
    with_fp = sorted(label for label, m in metrics.items() if m["tracker"] is None and m["false_positives"])
    assert result["fpRows"] == len(with_fp) == 2
    assert sorted(result["fpMethods"]) == with_fp

    shot = tmp_path / "page.png"
    height = min(int(result["height"]), 16000)
    done = _chromium(chromium, tmp_path / "profile", f"--window-size=1200,{height}", f"--screenshot={shot}",
                     report.as_uri())
    assert shot.is_file(), done.stderr[-2000:]
    image = cv2.imread(str(shot))
    assert image.shape[:2] == (height, 1200)
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    assert grey.std() > 10  # not a blank page
    packed = (image[..., 0].astype(np.int32) << 16) | (image[..., 1].astype(np.int32) << 8) | image[..., 2]
    assert np.unique(packed).size > 100  # text, figures and colours, not a flat fill
    assert (grey < 100).mean() > 0.005  # dark ink (text, lines) is present
