"""Every list of formats, in help texts and docs, is the reader registry's (they used to drift: yolo and voc
missing from ``clips add --help``, detrac from ``clips inspect --help``, YOLO and VOC from docs/formats.md)."""

from __future__ import annotations

import re
import typing
from pathlib import Path

import pytest

from omnibench.cli import main
from omnibench.clips.choices import FORMAT_NAMES, TARGET_NAMES
from omnibench.clips.convert import TARGETS
from omnibench.clips.loader import FORMATS, READERS, Manifest

DOCS = Path(__file__).resolve().parents[2] / "docs"


def test_the_format_names_are_the_reader_registry():
    assert tuple(READERS) == FORMAT_NAMES == FORMATS
    assert typing.get_args(Manifest.model_fields["format"].annotation) == FORMAT_NAMES
    assert TARGETS == TARGET_NAMES


def help_text(args: list[str], capsys, monkeypatch) -> str:
    monkeypatch.setenv("COLUMNS", "400")
    monkeypatch.setenv("TERMINAL_WIDTH", "400")
    with pytest.raises(SystemExit):
        main([*args, "--help"])
        raise SystemExit(0)
    return " ".join(capsys.readouterr().out.split())


@pytest.mark.parametrize("args, option, names", [
    (["clips", "add"], "--format", tuple(f for f in FORMAT_NAMES if f != "native")),
    (["clips", "inspect"], "--format", FORMAT_NAMES),
    (["clips", "convert"], "--to", TARGET_NAMES),
    (["evaluate"], "--format", FORMAT_NAMES),
])
def test_help_texts_list_every_format(capsys, monkeypatch, args, option, names):
    text = help_text(args, capsys, monkeypatch)
    described = text[text.index(option):]
    for name in names:
        assert re.search(rf"\b{name}\b", described[:400]), (args, name)
    if args == ["clips", "add"]:
        assert not re.search(r"\bnative\b", described[:200])


def test_docs_formats_lists_every_format():
    text = (DOCS / "formats.md").read_text()
    rows = re.findall(r"^\| `(\w+)` \|", text, flags=re.M)
    assert set(FORMAT_NAMES) - {"native"} <= set(rows)
    manifest_line = next(line for line in text.splitlines() if line.startswith("format:"))
    assert re.findall(r"\b\w+\b", manifest_line.split("#", 1)[1].replace("|", " ")) == list(FORMAT_NAMES)
    add = text[text.index("### Registering a foreign clip"):]
    detected = add[add.index("detects the format"):add.index("reads it with the given frames")]
    for name in ("MOT", "COCO", "CVAT", "DETRAC", "CDnet", "YOLO", "VOC"):
        assert name in detected, name
    convert_line = next(line for line in text.splitlines() if line.startswith("`omnibench clips convert SRC DST"))
    assert convert_line.split("--to ", 1)[1].split("`", 1)[0] == "|".join(TARGET_NAMES)
