"""In a real browser: the video ``omnibench render`` writes plays, and the report's failure-case galleries load."""

from __future__ import annotations

import shutil

import pytest

from omnibench.reporting.render import load_overlay_tables, render_video
from omnibench.reporting.report import build_report
from omnibench.rundir import RunDirectory
from tests.browser.chromium import probe, probe_copy

pytestmark = [pytest.mark.browser, pytest.mark.slow]

VIDEO_PROBE = """
const v = document.getElementById("v");
v.addEventListener("error", () => report({error: v.error ? v.error.code : -1}));
let first = null;
v.addEventListener("timeupdate", () => {
  if (first === null) first = v.currentTime;
  if (v.currentTime >= 1.0) report({first: first, time: v.currentTime, width: v.videoWidth, height: v.videoHeight,
                                    duration: v.duration});
});
"""

REPORT_PROBE = """
window.addEventListener("load", () => {
  const dr = document.getElementById("detection-rate");
  const link = dr ? Array.from(dr.querySelectorAll("a")).find(a => a.getAttribute("href") === "#failure-cases") : null;
  const target = document.getElementById("failure-cases");
  const pages = target ? Array.from(target.querySelectorAll("a")).map(a => a.getAttribute("href"))
                              .filter(h => h.startsWith("gallery/")) : [];
  report({link: link ? link.textContent : null, target: target ? target.tagName : null, pages: pages});
});
"""

GALLERY_PROBE = """
window.addEventListener("load", () => {
  const images = Array.from(document.images);
  report({images: images.length, loaded: images.filter(i => i.complete && i.naturalWidth > 0).length,
          broken: images.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.getAttribute("src")),
          back: Array.from(document.querySelectorAll("a")).map(a => a.getAttribute("href"))
                     .filter(h => h.includes("report.html"))});
});
"""


def test_the_rendered_video_plays(chromium, scene_run, tmp_path):
    run = RunDirectory(scene_run)
    entry = run.eval_job("scene", "proposed")
    video = render_video(run.open_clip("scene"), load_overlay_tables(run, entry, "paper_kalman"),
                         tmp_path / "overlay.webm", stop=45)  # 3 s at 15 fps
    page = tmp_path / "video.html"
    page.write_text('<!DOCTYPE html><html><body><video id="v" src="overlay.webm" muted autoplay playsinline>'
                    "</video></body></html>", encoding="utf-8")
    result = probe(chromium, probe_copy(page, VIDEO_PROBE, "video-probe.html"), tmp_path / "profile", 8000)
    assert video.name == "overlay.webm"
    assert "error" not in result, result
    assert result["time"] >= 1.0 > result["first"]  # time advanced while it played
    assert (result["width"], result["height"]) == (480, 240)
    assert result["duration"] == pytest.approx(3.0, abs=0.1)


def test_the_report_links_galleries_whose_crops_load(chromium, scene_run, tmp_path):
    folder = tmp_path / "run"
    shutil.copytree(scene_run, folder)
    build_report(folder, ["html"])
    found = probe(chromium, probe_copy(folder / "report.html", REPORT_PROBE, "report-probe.html"),
                  tmp_path / "profile")
    assert found["link"] and found["target"] == "SECTION"  # the detection-rate section's link resolves
    assert sorted(found["pages"]) == ["gallery/mog2.html", "gallery/proposed.html"]
    for href in found["pages"]:
        page = folder / href
        seen = probe(chromium, probe_copy(page, GALLERY_PROBE, f"probe-{page.name}"), tmp_path / "profile")
        assert seen["images"] > 0 and seen["broken"] == [] and seen["loaded"] == seen["images"], seen
        assert seen["back"] == ["../report.html#failure-cases"]
