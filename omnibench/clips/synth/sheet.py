"""Contact sheet: a few frames of each preset, dual-fisheye and ERP (issue 4 acceptance 4).

Each row is one preset; each pair of columns shows one frame as the camera delivers it
(dual-fisheye) and after the detectors' ERP conversion
(:class:`omnibench.camera.dualfisheye.ErpConverter`), with the ground-truth boxes drawn on
the ERP view. Frames are rendered in memory (nothing else is written).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from omnibench import storage
from omnibench.camera.dualfisheye import ErpConverter
from omnibench.clips.synth.generate import SceneRun, resolve_scene
from omnibench.clips.synth.presets import PRESETS, scene_for
from omnibench.errors import OmnibenchError

_CLASS_COLOURS = {"vehicle": (0, 200, 255), "pedestrian": (60, 255, 60), "cyclist": (255, 160, 0),
                  "wheelchair": (255, 0, 255)}


def _boxes(image: np.ndarray, objects: Sequence) -> None:
    width = image.shape[1]
    for o in objects:
        if o.ignore:
            continue
        colour = _CLASS_COLOURS.get(o.cls, (255, 255, 255))
        x, y, w, h = o.box.as_tuple()
        for shift in (0, -width):  # boxes crossing the seam continue at the left edge
            x0 = int(round(x + shift))
            if x0 + w < 0:
                continue
            cv2.rectangle(image, (x0, int(round(y))), (int(round(x0 + w)), int(round(y + h))), colour, 1)


def _caption(image: np.ndarray, text: str) -> None:
    cv2.putText(image, text, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 3, cv2.LINE_AA)
    cv2.putText(image, text, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)


def contact_sheet(out: str | Path, presets: Sequence[str] | None = None, seed: int = 1, seconds: float = 4.0,
                  frames: int = 2, size: tuple[int, int] = (640, 320), boxes: bool = True) -> Path:
    """Render ``frames`` frames spread over ``seconds`` of each preset into one PNG.

    Parameters
    ----------
    out : str or Path
        PNG file to write.
    presets : sequence of str, optional
        Preset names or scene files (default: every preset).
    seed : int
        Seed of every scene.
    seconds : float
        Length of the rendered stretch; frames are taken evenly over it.
    frames : int
        Frames per preset (each shown as dual-fisheye and ERP).
    size : tuple of int
        Dual-fisheye and ERP size of each tile.
    boxes : bool
        Draw the ground-truth boxes on the ERP tiles.
    """
    names = list(presets) if presets else list(PRESETS)
    if frames < 1:
        raise OmnibenchError("frames", "must be at least 1")
    rows = []
    for name in names:
        scene = resolve_scene(scene_for(name), seconds, None, size)
        run = SceneRun(scene, seed)
        converter = ErpConverter(run.calib, scene.erp_size)
        wanted = set(np.linspace(0, run.num_frames - 1, frames).round().astype(int).tolist())
        tiles = []
        for k, rendered, objects in run.frames():
            if k not in wanted:
                continue
            df = rendered.image.copy()
            erp = converter.convert(rendered.image)
            if boxes:
                _boxes(erp, objects)
            _caption(df, f"{scene.name} t={k / scene.fps:.1f}s dual-fisheye")
            _caption(erp, f"{scene.name} ERP, {sum(not o.ignore for o in objects)} GT objects")
            tiles += [df, erp]
        rows.append(np.hstack(tiles))
    sheet = np.vstack(rows)
    ok, png = cv2.imencode(".png", sheet)
    if not ok:
        raise OmnibenchError(str(out), "cannot encode the contact sheet")
    return storage.write_bytes(out, png.tobytes())
