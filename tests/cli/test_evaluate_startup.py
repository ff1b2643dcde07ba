"""What ``omnibench evaluate`` loads: none of the reporting, plotting or cluster libraries, nor the runner, nor
OpenCV, the compiled kernels, ``scipy.stats`` or the whole of ``scipy.optimize``.

Run in a fresh interpreter on a small MOTChallenge sequence without frames, so that what another test imported
does not hide an import (the probe of ``tests/cli/test_startup.py``). The sequence has enough objects for every
interval rule that scores it to run (the exact binomial interval of the object-level rate among them), so a
library that only an interval or an assignment needs would show.
"""

from __future__ import annotations

import json

from tests.cli.test_startup import PROBE, _python

#: Never needed to score a MOTChallenge result file: the reporting, plotting and cluster libraries, the runner,
#: OpenCV and the compiled kernels (no frame is read), scipy.stats (the intervals use scipy.special) and
#: scipy.optimize as a package (its assignment solver is loaded alone, omnibench.evaluation.lsap).
NOT_FOR_EVALUATE = ("matplotlib", "dask", "distributed", "sklearn", "jinja2", "omnibench.reporting",
                    "omnibench.runner", "omnibench.gate", "cv2", "numba", "scipy.stats", "scipy.optimize._optimize",
                    "omnibench.camera.bilinear")
OBJECTS, FRAMES = 8, 40


def _sequence(tmp_path):
    seq = tmp_path / "SEQ"
    (seq / "gt").mkdir(parents=True)
    rows = [(f, k, 40 + 110 * k + f, 100 + 5 * k, 20, 40) for f in range(1, FRAMES + 1) for k in range(1, OBJECTS + 1)]
    (seq / "gt" / "gt.txt").write_text("".join(f"{f},{k},{x},{y},{w},{h},1,1,1\n" for f, k, x, y, w, h in rows))
    (seq / "seqinfo.ini").write_text(f"[Sequence]\nname=SEQ\nframeRate=30\nseqLength={FRAMES}\nimWidth=1000\n"
                                     "imHeight=500\n")
    pred = tmp_path / "pred.txt"
    # every object found, a switch of object 1's id half-way, a miss of object 2 and a false positive per frame
    pred.write_text("".join(f"{f},{k if (k, f > FRAMES // 2) != (1, True) else 99},{x + 1},{y},{w},{h},1,-1,-1,-1\n"
                            for f, k, x, y, w, h in rows if (k, f) != (2, 7))
                    + "".join(f"{f},500,950,400,20,40,1,-1,-1,-1\n" for f in range(1, FRAMES + 1)))
    return seq, pred


def test_evaluate_loads_no_reporting_plotting_cluster_or_image_library(tmp_path):
    seq, pred = _sequence(tmp_path)
    argv = ["evaluate", "--gt", str(seq), "--pred", str(pred), "--matching", "iou", "-o", str(tmp_path / "m.json")]
    done = _python("-c", PROBE.format(heavy=NOT_FOR_EVALUATE, argvs=[argv]))
    assert done.returncode == 0, done.stderr
    loaded = json.loads(done.stdout.strip().splitlines()[-1])
    metrics = json.loads((tmp_path / "m.json").read_text())["methods"]["pred+tracks"]
    assert metrics["tracking"]["clear"]["idsw"] == 1 and metrics["tracking"]["clear"]["fn"] == 1  # the command ran
    cell = metrics["detection_rate"]["pedestrian"]["all"]["object"]
    assert cell["units"] == OBJECTS and 0.0 < cell["low"] < 1.0  # an exact binomial interval was computed
    assert loaded == {key: [] for key in loaded}, f"imported by evaluate: {loaded}"
