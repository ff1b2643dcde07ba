"""Contact sheet: a few frames of each preset, dual-fisheye and ERP.

Each row is one preset; each pair of columns shows one frame as the camera delivers it
(dual-fisheye) and after the detectors' ERP conversion
(:class:`omnibench.camera.dualfisheye.ErpConverter`), with the ground-truth boxes drawn on
the ERP view. A scene with the downward-fisheye rig (``docs/fisheye.md``) shows its square frame,
as is and with the boxes (the detectors read it unconverted), centred in tiles of the same
size. Frames are rendered in memory (nothing else is written).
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


def _padded(image: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """``image`` centred on a black tile of ``size`` ``(W, H)`` (it is at most that large)."""
    tile = np.zeros((size[1], size[0], 3), np.uint8)
    y, x = (size[1] - image.shape[0]) // 2, (size[0] - image.shape[1]) // 2
    tile[y:y + image.shape[0], x:x + image.shape[1]] = image
    return tile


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
        Dual-fisheye and ERP size of each tile (a fisheye frame is ``min(size)`` square).
    boxes : bool
        Draw the ground-truth boxes on the ERP (or fisheye) tiles.
    """
    names = list(presets) if presets else list(PRESETS)
    if frames < 1:
        raise OmnibenchError("frames", "must be at least 1")
    rows = []
    for name in names:
        scene = scene_for(name)
        fisheye = scene.rig is not None
        scene = resolve_scene(scene, seconds, None, (min(size), min(size)) if fisheye else size)
        run = SceneRun(scene, seed)
        converter = None if fisheye else ErpConverter(run.calib, scene.erp_size)
        wanted = set(np.linspace(0, run.num_frames - 1, frames).round().astype(int).tolist())
        tiles = []
        for k, rendered, objects in run.frames():
            if k not in wanted:
                continue
            df = rendered.image.copy()
            view = rendered.image.copy() if converter is None else converter.convert(rendered.image)
            if boxes:
                _boxes(view, objects)
            if fisheye:
                df, view = _padded(df, size), _padded(view, size)
            _caption(df, f"{scene.name} t={k / scene.fps:.1f}s {'fisheye' if fisheye else 'dual-fisheye'}")
            _caption(view, f"{scene.name} {'fisheye' if fisheye else 'ERP'}, "
                           f"{sum(not o.ignore for o in objects)} GT objects")
            tiles += [df, view]
        rows.append(np.hstack(tiles))
    sheet = np.vstack(rows)
    ok, png = cv2.imencode(".png", sheet)
    if not ok:
        raise OmnibenchError(str(out), "cannot encode the contact sheet")
    return storage.write_bytes(out, png.tobytes())
