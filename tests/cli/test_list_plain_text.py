"""``omnibench list`` shows docstring text as a reader sees it: no reStructuredText markup in its table or its JSON,
of every kind (:func:`omnibench.plaintext.plain_text`)."""

from __future__ import annotations

import json
import re

import pytest

from omnibench import registry
from omnibench.cli import main
from omnibench.cli.components import LIST_KINDS
from omnibench.plaintext import plain_text

#: What RST inline markup looks like: literals, roles, links and references, strong text.
MARKUP = re.compile(r"``|:[a-z]+(?::[a-z]+)?:`|`[^`]+`_|(?<![\w*])\*\*\S")


def _list(capsys, *args: str) -> str:
    try:
        main(["list", *args])
    except SystemExit as exc:
        assert not exc.code, exc.code
    out, err = capsys.readouterr()
    assert not err
    return out


@pytest.mark.parametrize(("text", "plain"), [
    ("``T_h`` of ``docs/reconstructions.md#search-region``", "T_h of docs/reconstructions.md#search-region"),
    (":class:`~omnibench.camera.seam.Box` and :func:`open_clip <omnibench.clips.loader.open_clip>`",
     "Box and open_clip"),
    (":py:meth:`Clip.open_frames`, `the MOT page <https://motchallenge.net>`_, `target`_", "Clip.open_frames, "
     "the MOT page, target"),
    ("**strong**, *emphasis*, ``**kwargs`` kept, 2 * x * y, a*b, \\*escaped\\*", "strong, emphasis, **kwargs kept, "
     "2 * x * y, a*b, *escaped*"),
    ("plain text: 3 m, [P] Sec. V-B (docs/metrics.md)", "plain text: 3 m, [P] Sec. V-B (docs/metrics.md)"),
])
def test_plain_text_known_answers(text, plain):
    assert plain_text(text) == plain


def test_the_docstrings_do_carry_markup_that_list_takes_out():
    # the test below would pass vacuously if no summary or parameter description had any markup
    raw = [p.doc for reg in (registry.detectors, registry.trackers, registry.metrics) for info in reg.infos()
           for p in info.params] + [info.summary for info in registry.metrics.infos()]
    assert sum(bool(MARKUP.search(t)) for t in raw) >= 10


@pytest.mark.parametrize("kind", LIST_KINDS)
def test_list_output_of_every_kind_has_no_rst_markup(capsys, kind):
    text = _list(capsys, kind)
    shown = json.loads(_list(capsys, kind, "--json"))
    assert len(shown) >= 3
    assert not MARKUP.findall(text), MARKUP.findall(text)[:5]
    descriptions = [e["summary"] for e in shown] + [p["description"] for e in shown for p in e.get("params", [])]
    assert not [d for d in descriptions if MARKUP.search(d)]
    one = _list(capsys, kind, shown[0]["name"])
    assert not MARKUP.search(one) and shown[0]["name"] in one


def test_list_keeps_the_words_of_a_description(capsys):
    # proposed's processing resolution cites its reconstruction page: the path stays, the literal marks go
    entry = json.loads(_list(capsys, "detectors", "proposed", "--json"))
    cited = [p["description"] for p in entry["params"] if "docs/reconstructions.md#" in p["description"]]
    assert cited and all("``" not in d for d in cited)
    assert "docs/reconstructions.md#" in _list(capsys, "detectors", "proposed")
