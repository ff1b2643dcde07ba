"""The report's axes titles are given their place (``figures.common.axes_title``): the files are those made with the
place matplotlib finds for them at every layout pass."""

from __future__ import annotations

import importlib
import pkgutil

import omnibench.reporting.figures as figure_package
from omnibench.reporting.assemble import assemble
from omnibench.reporting.figures import common
from omnibench.rundir import RunDirectory


def _figures(scene_run) -> dict[str, tuple[bytes, bytes]]:
    content = assemble(RunDirectory(scene_run), with_strip=False)
    return {fig.name: (fig.png, fig.svg) for fig in content.figures()}


def _placed_by_matplotlib(ax, text, *, loc=None, fontsize=None) -> None:
    ax.set_title(text, loc=loc, **({} if fontsize is None else {"fontsize": fontsize}))


def test_given_title_places_draw_the_files_of_found_ones(scene_run, monkeypatch):
    given = _figures(scene_run)
    original, patched = common.axes_title, 0
    for info in pkgutil.iter_modules(figure_package.__path__):
        module = importlib.import_module(f"{figure_package.__name__}.{info.name}")
        if module is not common and getattr(module, "axes_title", None) is original:
            monkeypatch.setattr(module, "axes_title", _placed_by_matplotlib)
            patched += 1
    assert patched >= 4
    found = _figures(scene_run)
    assert set(given) == set(found) and len(given) >= 6
    for name, (png, svg) in given.items():
        assert png == found[name][0], name
        assert svg == found[name][1], name
