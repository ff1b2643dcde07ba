"""Measure the memory of reading one native clip, in a fresh process (run as a script).

Usage: ``python clips_memory_probe.py CLIP.omnibench.json`` prints one JSON object:

* ``baseline_rss``: resident memory after the imports, before the clip is opened;
* ``peak_rss``: the process's peak resident memory (``ru_maxrss``) after opening the clip and
  decoding every frame and label mask;
* ``open_growth``: resident memory added by opening the clip (the annotations in memory);
* ``stream_growth``: the largest resident memory added while streaming frames and label masks,
  over what the opened clip already held;
* ``stream_traced_peak``: tracemalloc's peak of Python/numpy allocations while streaming.
"""

from __future__ import annotations

import json
import resource
import sys
import tracemalloc

import psutil

from omnibench.clips.formats.native import read_native


def measure(path: str) -> dict[str, float]:
    proc = psutil.Process()
    baseline = proc.memory_info().rss
    clip = read_native(path)
    opened = proc.memory_info().rss
    tracemalloc.start()
    peak = opened
    frames = 0
    for i, _frame in enumerate(clip.frames()):
        if clip.label_mask is not None:
            clip.label_mask(i)
        frames += 1
        if i % 50 == 0:
            peak = max(peak, proc.memory_info().rss)
    traced_peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    peak = max(peak, proc.memory_info().rss)
    return {"frames": frames, "baseline_rss": baseline, "open_growth": opened - baseline,
            "stream_growth": peak - opened, "stream_traced_peak": traced_peak,
            "peak_rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}


if __name__ == "__main__":
    print(json.dumps(measure(sys.argv[1])))
