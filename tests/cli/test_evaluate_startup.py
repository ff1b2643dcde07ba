"""What ``omnibench evaluate`` loads: none of the reporting, plotting or cluster libraries, nor the runner.

Run in a fresh interpreter on a small MOTChallenge sequence without frames, so that what another test imported
does not hide an import (the probe of ``tests/cli/test_startup.py``).
"""

from __future__ import annotations

import json

from tests.cli.test_startup import PROBE, _python

#: Never needed to score a result file.
NOT_FOR_EVALUATE = ("matplotlib", "dask", "distributed", "sklearn", "jinja2", "omnibench.reporting",
                    "omnibench.runner", "omnibench.gate")


def test_evaluate_loads_no_reporting_plotting_or_cluster_library(tmp_path):
    seq = tmp_path / "SEQ"
    (seq / "gt").mkdir(parents=True)
    (seq / "gt" / "gt.txt").write_text("".join(f"{f},1,100,100,20,40,1,1,1\n" for f in range(1, 11)))
    (seq / "seqinfo.ini").write_text("[Sequence]\nname=SEQ\nframeRate=30\nseqLength=10\nimWidth=1000\nimHeight=500\n")
    pred = tmp_path / "pred.txt"
    pred.write_text("".join(f"{f},1,101,100,20,40,1,-1,-1,-1\n" for f in range(1, 11)))
    argv = ["evaluate", "--gt", str(seq), "--pred", str(pred), "-o", str(tmp_path / "m.json")]
    done = _python("-c", PROBE.format(heavy=NOT_FOR_EVALUATE, argvs=[argv]))
    assert done.returncode == 0, done.stderr
    loaded = json.loads(done.stdout.strip().splitlines()[-1])
    assert (tmp_path / "m.json").is_file()  # the command ran
    assert loaded == {key: [] for key in loaded}, f"imported by evaluate: {loaded}"
