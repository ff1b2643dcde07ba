"""The bulk MOTChallenge readers equal the line readers (``omnibench.clips.formats.mot_text``).

Every crafted file is read twice: as it is (the bulk path where it applies) and with the bulk parser switched off
(the line reader alone). The objects per frame, the id flag and the warnings of the ground truth, the result
table, and, for malformed files, the one-line error, must be the same.
"""

from __future__ import annotations

import pandas as pd
import pytest

from omnibench.clips.classes import ClassMap
from omnibench.clips.formats import mot, mot_text
from omnibench.clips.formats.mot import MOT_DEFAULT_LABELS, read_mot_ground_truth, read_mot_results
from omnibench.clips.formats.object_table import FrameTable
from omnibench.errors import OmnibenchError

SIZE = (640, 320)
VALID = {
    "nine fields": "1,1,10,20,30,40,1,1,1\n1,2,100.5,20,30,40,0,1,0.5\n3,1,12,20,30,40,1,7,1\n2,5,0,0,1e1,4,1,12,1.5\n",
    "six fields": "1,1,10,20,30,40\n2,1,11,20,30,40\n2,2,300,200,10,10\n",
    "seven fields": "1,1,10,20,30,40,0\n2,1,11,20,30,40,1\n",
    "ten fields (MOT15)": "1,1,10,20,30,40,1,-1,-1,-1\n2,3,11,20,30,40,0.5,-1,-1,-1\n",
    "no ids": "1,-1,10,20,30,40,1,1,1\n2,-1,11,20,30,40,1,1,1\n",
    "crlf and blank lines": "1,1,10,20,30,40,1,1,1\r\n\r\n2,1,11,20,30,40,1,1,1\r\n\n",
    "ids past 2**53": "1,9007199254740993,10,20,30,40,1,1,1\n1,9223372036854775807,50,20,30,40,1,1,1\n",
    "unsorted frames": "3,1,10,20,30,40,1,1,1\n1,1,11,20,30,40,1,1,1\n3,2,50,20,30,40,1,1,1\n1,2,60,20,30,40,1,1,1\n",
    "spaces (line reader)": "1, 1, 10, 20, 30, 40, 1, 1, 1\n",
    "ragged (line reader)": "1,1,10,20,30,40\n2,1,11,20,30,40,1,1,1\n",
    "class 1.0 and exponent frame": "1,1,10,20,30,40,1,1.0,1\n1e0,2,10,20,30,40,1,1,1\n1.0,3,1,2,3,4,1,1,1\n",
    "large id written 9.007199254740993e15 (line reader)": "1,9.007199254740993e15,10,20,30,40,1,1,1\n",
    "wrapped on ERP": "1,1,-10,20,30,40,1,1,1\n1,2,639.5,20,30,40,1,1,1\n2,1,-0.25,20,30,40,1,1,1\n",
    "empty": "",
    "many digits": "1,1,10.123456789012345678,20.000000000000001,30.5e0,40,1,1,1\n",
}
MALFORMED = {
    "five fields": "1,1,10,20,30,40\n2,1,10,20,30\n",
    "empty box field": "1,1,,20,30,40,1,1,1\n",
    "frame 0": "1,1,10,20,30,40,1,1,1\n0,1,10,20,30,40,1,1,1\n",
    "frame not an integer": "1.5,1,10,20,30,40,1,1,1\n",
    "id -2": "1,-2,10,20,30,40,1,1,1\n",
    "id past 64 bits": "1,99999999999999999999,10,20,30,40,1,1,1\n",
    "negative width": "1,1,10,20,-30,40,1,1,1\n2,1,10,20,30,40,1,1,1\n",
    "box past the bound": "1,1,10,20,3e7,40,1,1,1\n",
    "infinite box": "1,1,1e400,20,30,40,1,1,1\n",
    "letters": "1,1,10,20,30,40,1,1,1\n1,2,ten,20,30,40,1,1,1\n",
    "unknown class": "1,1,10,20,30,40,1,99,1\n",
    "outside the image": "1,1,10,20,30,40,1,1,1\n2,1,10,900,30,40,1,1,1\n",
    "past the last frame": "1,1,10,20,30,40,1,1,1\n9,1,10,20,30,40,1,1,1\n",
    "duplicate id": "1,1,10,20,30,40,1,1,1\n1,1,50,20,30,40,1,1,1\n",
    "ids and no ids": "1,1,10,20,30,40,1,1,1\n2,-1,10,20,30,40,1,1,1\n",
    "not text": b"1,1,10,20,30,40\n\xff\xfe\n",
}


def _write(tmp_path, text):
    path = tmp_path / "gt.txt"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


def _line_reader_only(monkeypatch):
    monkeypatch.setattr(mot, "parse_rows", lambda *args, **kwargs: None)


def _ground_truth(path, periodic):
    out = read_mot_ground_truth(path, ClassMap(MOT_DEFAULT_LABELS, "t"), 5, SIZE[0] if periodic else None, SIZE,
                                mot.mot_rules("SEQ"))
    gt, has_ids, warnings = out
    return {f: gt[f] for f in gt}, has_ids, warnings, type(gt)


def _outcome(fn):
    try:
        return fn()
    except OmnibenchError as exc:
        return ("error", str(exc))


@pytest.mark.parametrize("periodic", [False, True], ids=["perspective", "erp"])
@pytest.mark.parametrize("name", list(VALID) + list(MALFORMED))
def test_ground_truth_bulk_equals_line_reader(tmp_path, monkeypatch, name, periodic):
    path = _write(tmp_path, VALID.get(name, MALFORMED.get(name)))
    bulk = _outcome(lambda: _ground_truth(path, periodic))
    _line_reader_only(monkeypatch)
    line = _outcome(lambda: _ground_truth(path, periodic))
    assert bulk[:3] == line[:3] if bulk[0] != "error" else bulk == line
    assert (bulk[0] == "error") == (name in MALFORMED)
    if name in MALFORMED:
        assert f"{path}" in bulk[1] and "\n" not in bulk[1]


def test_the_bulk_path_reads_plain_files_and_leaves_the_rest(tmp_path):
    plain = ("nine fields", "six fields", "ten fields (MOT15)", "crlf and blank lines", "ids past 2**53",
             "unsorted frames", "many digits")
    for name in plain:
        assert mot_text.parse_rows(_write(tmp_path, VALID[name])) is not None, name
        if name != "ids past 2**53":  # frame 1 objects ... of a clip of 5 frames
            gt, _, _ = read_mot_ground_truth(_write(tmp_path, VALID[name]), ClassMap(MOT_DEFAULT_LABELS, "t"), 5,
                                             None, SIZE, mot.mot_rules("SEQ"))
            assert isinstance(gt, FrameTable), name
    for name in ("spaces (line reader)", "ragged (line reader)", "large id written 9.007199254740993e15 (line reader)"):
        path = _write(tmp_path, VALID[name])
        assert mot_text.parse_rows(path, extra=lambda n: (6, 7, 8) if n >= 9 else ()) is None, name


def test_large_ids_stay_exact(tmp_path):
    gt, _, _ = read_mot_ground_truth(_write(tmp_path, VALID["ids past 2**53"]), ClassMap(MOT_DEFAULT_LABELS, "t"), 5,
                                     None, SIZE)
    assert [o.track_id for o in gt[0]] == [2**53 + 1, 2**63 - 1]
    gt, _, _ = read_mot_ground_truth(_write(tmp_path, VALID["large id written 9.007199254740993e15 (line reader)"]),
                                     ClassMap(MOT_DEFAULT_LABELS, "t"), 5, None, SIZE)
    assert [o.track_id for o in gt[0]] == [2**53 + 1]


@pytest.mark.parametrize("name", list(VALID) + list(MALFORMED))
def test_results_bulk_equals_line_reader(tmp_path, monkeypatch, name):
    path = _write(tmp_path, VALID.get(name, MALFORMED.get(name)))
    bulk = _outcome(lambda: read_mot_results(path))
    _line_reader_only(monkeypatch)
    line = _outcome(lambda: read_mot_results(path))
    if isinstance(line, pd.DataFrame):
        assert isinstance(bulk, pd.DataFrame), bulk
        pd.testing.assert_frame_equal(bulk, line, check_exact=True)
    else:
        assert bulk == line
