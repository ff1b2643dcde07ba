"""Method styles: fixed for the paper's methods, distinct for all, independent of order."""

from __future__ import annotations

from omnibench.reporting.style import MethodStyles


def test_paper_methods_keep_their_style_whatever_the_order():
    a = MethodStyles([("proposed", "proposed"), ("con1", "con1"), ("s1", "s1_blocks")])
    b = MethodStyles([("s1", "s1_blocks"), ("con1", "con1"), ("proposed", "proposed")])
    assert a["proposed"] == b["proposed"]
    assert a["con1"] == b["con1"]
    assert a["s1"] == b["s1"]


def test_every_method_looks_different_in_colour_marker_and_line():
    methods = [(f"m{i}", n) for i, n in enumerate(["proposed", "con1", "con2", "con3", "a", "b", "c", "d"])]
    styles = MethodStyles(methods)
    looks = [styles[label] for label, _ in methods]
    assert len({s.colour for s in looks}) == len(looks)
    assert len({s.marker for s in looks}) == len(looks)
    assert len({str(s.linestyle) for s in looks}) == len(looks)


def test_two_variants_of_one_paper_method_get_different_styles():
    styles = MethodStyles([("proposed-a", "proposed"), ("proposed-b", "proposed")])
    assert styles["proposed-a"] != styles["proposed-b"]
    assert styles.ordered(["proposed-b", "proposed-a", "x"]) == ["proposed-a", "proposed-b", "x"]
