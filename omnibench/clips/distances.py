"""Ground distance of ground-truth objects: annotated, else from a calibrated camera, else unknown.

The ground distance comes from the annotation when present, else
from the camera geometry when the camera is calibrated (``docs/reconstructions.md#ground-distance``: from
the bottom centre of the box), else it stays None — it is never invented. The camera
geometry is :func:`omnibench.clips.camera.geometry_for`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace

from omnibench.clips.formats.object_table import FrameTable
from omnibench.clips.model import ClipInfo, GroundTruthObject


def with_ground_distances(info: ClipInfo, ground_truth: Mapping[int, tuple[GroundTruthObject, ...]]
                          ) -> Mapping[int, tuple[GroundTruthObject, ...]]:
    """Fill missing ``distance_m`` from the clip's camera geometry when it is calibrated.

    Parameters
    ----------
    info : ClipInfo
        The clip (its ``camera`` block and reference size select the geometry).
    ground_truth : mapping
        Objects per frame; annotated distances are kept as they are.

    Returns
    -------
    mapping
        The same objects, with ``distance_m`` set where the geometry gives a finite
        ground distance (boxes whose bottom lies at or above the horizon stay None); a
        :class:`~omnibench.clips.formats.object_table.FrameTable` stays one and fills them on lookup.
    """
    if not info.camera:  # no camera block: uncalibrated, no geometry (and no camera models imported)
        return ground_truth if isinstance(ground_truth, FrameTable) else dict(ground_truth)
    from omnibench.clips.camera import geometry_for  # the camera models load OpenCV and the compiled kernels

    if isinstance(ground_truth, FrameTable):
        geometry = geometry_for(info, info.ref_size)
        return ground_truth if geometry is None else ground_truth.with_geometry(geometry)
    out = dict(ground_truth)
    if not any(o.distance_m is None for objs in ground_truth.values() for o in objs):
        return out
    geometry = geometry_for(info, info.ref_size)
    if geometry is None:
        return out
    for frame, objs in ground_truth.items():
        if any(o.distance_m is None for o in objs):
            out[frame] = tuple(_with_distance(o, geometry) for o in objs)
    return out


def _with_distance(obj: GroundTruthObject, geometry) -> GroundTruthObject:
    if obj.distance_m is not None:
        return obj
    d = geometry.box_distance(obj.box)
    if d is None or not math.isfinite(d):
        return obj
    return replace(obj, distance_m=float(d))
