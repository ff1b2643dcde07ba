"""Exact ground truth from the rendered ERP id buffer.

Per actor and frame: the box of its visible pixels in the id buffer (seam-aware, periodic
x convention of :mod:`omnibench.camera.seam`), the box of all its pixels ignoring
occluders (``full_box``), the visible fraction, the ground distance from the camera foot to
the actor's ground contact nearest the camera, its ground position and velocity in
camera-foot coordinates, its walking group, and its motion state (moving, seconds waited
so far: the ground rule of :mod:`omnibench.clips.motion`). Per pixel: CDnet codes 255 (object), 50 (cast shadow),
85 (outside the region of interest) and 0 (static).
"""

from __future__ import annotations

import numpy as np

from omnibench.camera.seam import Box
from omnibench.clips.model import GroundTruthObject
from omnibench.clips.synth.render import RenderedFrame
from omnibench.clips.synth.rig import CameraRig
from omnibench.clips.synth.shapes import Pose
from omnibench.clips.synth.traffic import Track

LABEL_STATIC, LABEL_SHADOW, LABEL_OUTSIDE_ROI, LABEL_OBJECT = 0, 50, 85, 255


def seam_box(pixels: np.ndarray, width: int) -> Box:
    """Bounding box of flat ERP pixel indices, wrapping across the seam by the largest column gap.

    The box starts right after the widest empty run of columns (circularly), so an object
    that straddles the left/right edge gets ``0 <= x < W`` and ``x + w > W``.
    """
    present = np.zeros(width, bool)
    present[pixels % width] = True
    cols = np.flatnonzero(present)  # the sorted distinct columns (as np.unique gives them, 4x faster)
    rows = pixels // width
    if cols.size == width:
        x0, span = 0, width
    else:
        gaps = np.diff(np.concatenate([cols, cols[:1] + width]))
        g = int(np.argmax(gaps))
        x0 = int(cols[(g + 1) % cols.size])
        x1 = int(cols[g]) + (width if cols[g] < x0 else 0)
        span = x1 - x0 + 1
    y0, y1 = int(rows.min()), int(rows.max())
    return Box(float(x0), float(y0), float(span), float(y1 - y0 + 1))


def plain_box(pixels: np.ndarray, width: int) -> Box:
    """Bounding box of flat pixel indices of a non-periodic image (a single fisheye frame)."""
    cols, rows = pixels % width, pixels // width
    x0, y0 = int(cols.min()), int(rows.min())
    return Box(float(x0), float(y0), float(int(cols.max()) - x0 + 1), float(int(rows.max()) - y0 + 1))


def ground_velocity(track: Track, j: int, fps: float) -> tuple[float, float]:
    """World ground velocity ``(vx, vz)`` in m/s of ``track`` at its ``j``-th frame.

    Central difference of the simulated positions (one-sided at the track's ends; zero for
    a one-frame track): exact where the velocity is constant over the three frames,
    second-order accurate where the actor accelerates or turns.
    """
    a, b = max(j - 1, 0), min(j + 1, len(track.x) - 1)
    if b == a:
        return 0.0, 0.0
    dt = (b - a) / fps
    return float(track.x[b] - track.x[a]) / dt, float(track.z[b] - track.z[a]) / dt


def frame_objects(rendered: RenderedFrame, frame_index: int, rig: CameraRig, erp_width: int,
                  annotate_max_m: float, fps: float, periodic: bool = True) -> tuple[GroundTruthObject, ...]:
    """Ground-truth objects of one rendered frame, ordered by track id; invisible actors are left out.

    ``erp_width`` is the width of the reference frame; ``periodic`` False (a single fisheye
    frame) gives plain boxes instead of seam-aware ones.
    """
    box_of = seam_box if periodic else plain_box
    out: list[GroundTruthObject] = []
    for hit in rendered.actors:
        visible = hit.footprint[rendered.ids[hit.footprint] == hit.index]
        if visible.size == 0:
            continue
        tr = hit.track
        j = frame_index - tr.first_frame
        pose = Pose(float(tr.x[j]), float(tr.z[j]), float(tr.heading[j]))
        distance = tr.body.shape.nearest_ground_distance(pose, rig.foot)
        moving, waiting = tr.motion_state(fps)
        out.append(GroundTruthObject(
            track_id=tr.track_id,
            cls=tr.body.cls,
            box=box_of(visible, erp_width),
            distance_m=round(distance, 4),
            ground_xy=tuple(round(v, 4) for v in rig.ground_xy(pose.x, pose.z)),
            visibility=round(min(1.0, visible.size / hit.full_pixels.size), 4),
            group_id=tr.group_id,
            ignore=distance > annotate_max_m,
            subclass=tr.body.subclass,
            full_box=box_of(hit.full_pixels, erp_width),
            ground_velocity=tuple(round(v, 4) for v in rig.ground_vector(*ground_velocity(tr, j, fps))),
            moving=bool(moving[j]),
            waiting_s=round(float(waiting[j]), 4),
        ))
    out.sort(key=lambda o: o.track_id)
    return tuple(out)


def label_image(rendered: RenderedFrame, roi: np.ndarray, erp_size: tuple[int, int]) -> np.ndarray:
    """CDnet-coded label image ``(H, W)`` uint8 of one frame in the reference frame ``erp_size``."""
    # object over shadow over static (255 > 50 > 0: a maximum), then outside the ROI over all: three whole-image
    # passes instead of three masked assignments
    labels = np.multiply(np.asarray(rendered.shadow, dtype=bool).view(np.uint8), np.uint8(LABEL_SHADOW))
    np.maximum(labels, np.multiply((rendered.ids > 0).view(np.uint8), np.uint8(LABEL_OBJECT)), out=labels)
    labels = np.where(np.asarray(roi, dtype=bool), labels, np.uint8(LABEL_OUTSIDE_ROI))
    return labels.reshape(erp_size[1], erp_size[0])
