"""Pixel F-measure of ``proposed`` and ``mog2`` on the real CDnet highway clip.

Official CDnet rules (``docs/metrics.md``) through :class:`omnibench.evaluation.pixel.PixelConfusion`:
scored frames 470..1700 (1-based; the clip's temporal ROI), pixels outside ``ROI.bmp``
or labelled 170 not counted, shadow (50) detected = false positive. Run with
``OMNIBENCH_DATA=/work/shared/data pytest -m slow -s tests/detectors/test_detectors_cdnet.py``.
"""

from __future__ import annotations

import pytest

from omnibench import registry
from omnibench.clips.formats.cdnet import read_cdnet
from omnibench.evaluation.pixel import PixelConfusion

#: CDnet highway's temporal ROI "470 1700" as a 0-based half-open range.
HIGHWAY_SCORED = (469, 1700)


def _confusion(detector_name: str, clip) -> PixelConfusion:
    detector = registry.detectors.create(detector_name)
    detector.reset(clip.info)
    start, stop = clip.info.evaluated_frames or HIGHWAY_SCORED
    confusion = PixelConfusion()
    outputs = (detector.process(frame, i) for i, frame in enumerate(clip.frames()))
    for out in (o for o in outputs if o is not None):
        if start <= out.frame_index < stop:
            confusion.add(out.mask, clip.label_mask(out.frame_index), clip.roi,
                          where=f"{clip.info.source} frame {out.frame_index}")
    return confusion


@pytest.mark.slow
@pytest.mark.data
def test_cdnet_highway_pixel_f_measure(data_root):
    clip = read_cdnet(data_root / "cdnet_highway")
    assert clip.info.projection == "perspective" and clip.roi is not None
    results = {name: _confusion(name, clip) for name in ("proposed", "mog2")}
    for name, confusion in results.items():
        m = confusion.metrics()
        print(f"\nCDnet highway {name}: F-measure {m.f_measure:.4f} precision {m.precision:.4f} "
              f"recall {m.recall:.4f} PWC {m.pwc:.3f} (frames {confusion.frames}, "
              f"TP {confusion.tp} FP {confusion.fp} FN {confusion.fn} TN {confusion.tn})")
        assert confusion.frames == HIGHWAY_SCORED[1] - HIGHWAY_SCORED[0]
        # a working GMM pipeline on this easy baseline video scores far above chance
        assert m.f_measure > 0.6 and m.precision > 0.5 and m.recall > 0.5
