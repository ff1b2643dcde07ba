"""Memory does not grow with clip length: frames stream to the encoder."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

_SCRIPT = """
import resource, sys
from omnibench.clips.synth.generate import generate_clip
from omnibench.clips.synth.presets import scene_for
generate_clip(scene_for("cloudy"), sys.argv[1], seed=3, seconds=float(sys.argv[2]), fps=10, size=(640, 320))
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def _peak_rss_kib(out: Path, seconds: float) -> int:
    done = subprocess.run([sys.executable, "-c", _SCRIPT, str(out), str(seconds)], check=True,
                          capture_output=True, text=True)
    return int(done.stdout.split()[-1])


@pytest.mark.slow
def test_peak_memory_does_not_grow_with_clip_length(tmp_path: Path) -> None:
    short = _peak_rss_kib(tmp_path / "short", 1.0)
    long = _peak_rss_kib(tmp_path / "long", 6.0)
    assert len(list((tmp_path / "long" / "labels").iterdir())) == 60
    # 6x the frames (50 more frames of 640x320x3 would be ~30 MiB if they were held)
    assert long - short < 15 * 1024, (short, long)


def test_a_clip_that_cannot_fit_on_the_disk_is_refused_before_anything_is_written(tmp_path: Path, monkeypatch) -> None:
    import shutil as shutil_module

    from omnibench.clips.synth import framestore
    from omnibench.clips.synth.generate import generate_clip
    from omnibench.clips.synth.presets import scene_for
    from omnibench.clips.synth.sensor import NOISE_PAD
    from omnibench.errors import OmnibenchError

    real = shutil_module.disk_usage
    frames = 20  # 2 s at 10 fps of 320x160
    needed = framestore.packed_store_bytes(frames, (320, 160), (160 + NOISE_PAD, 320 + NOISE_PAD))
    assert needed < framestore.raw_store_bytes(frames, (320, 160)) / 2  # the noise bank counts at its raw size
    monkeypatch.setattr(framestore.shutil, "disk_usage", lambda p: real(p)._replace(free=needed - 1))
    with pytest.raises(OmnibenchError, match=r"need 0\.0 GiB but only 0\.0 GiB are free .*sensor\.lossy"):
        generate_clip(scene_for("sunny"), tmp_path / "clip", seed=1, seconds=2, fps=10, size=(320, 160))
    assert not (tmp_path / "clip" / "frames.obf").exists() and not (tmp_path / "clip" / "labels").exists()
    monkeypatch.setattr(framestore.shutil, "disk_usage", lambda p: real(p)._replace(free=needed))
    generate_clip(scene_for("sunny"), tmp_path / "clip", seed=1, seconds=2, fps=10, size=(320, 160))
    assert (tmp_path / "clip" / "frames.obf").stat().st_size <= needed


def test_the_raw_store_checks_the_raw_size(tmp_path: Path, monkeypatch) -> None:
    import shutil as shutil_module

    from omnibench.clips.synth import framestore
    from omnibench.clips.synth.generate import generate_clip
    from omnibench.clips.synth.presets import scene_for
    from omnibench.errors import OmnibenchError

    real = shutil_module.disk_usage
    needed = framestore.raw_store_bytes(20, (320, 160))
    assert needed == 128 + 20 * 320 * 160 * 3
    monkeypatch.setattr(framestore.shutil, "disk_usage", lambda p: real(p)._replace(free=needed - 1))
    with pytest.raises(OmnibenchError, match=r"need 0\.0 GiB"):
        generate_clip(scene_for("sunny"), tmp_path / "clip", seed=1, seconds=2, fps=10, size=(320, 160), raw_frames=True)
    monkeypatch.setattr(framestore.shutil, "disk_usage", lambda p: real(p)._replace(free=needed))
    generate_clip(scene_for("sunny"), tmp_path / "clip", seed=1, seconds=2, fps=10, size=(320, 160), raw_frames=True)
    assert (tmp_path / "clip" / "frames.npy").stat().st_size == needed
