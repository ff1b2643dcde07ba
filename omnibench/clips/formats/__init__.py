"""Readers and writers of annotation formats (native, MOTChallenge, CDnet, COCO, CVAT)."""

from typing import TYPE_CHECKING

from omnibench._lazy import attach

if TYPE_CHECKING:  # the names attach() offers, for the type checker (tests/foundation/test_lazy_faces.py)
    from omnibench.clips.formats.cdnet import read_cdnet as read_cdnet
    from omnibench.clips.formats.coco import read_coco as read_coco
    from omnibench.clips.formats.coco import write_coco as write_coco
    from omnibench.clips.formats.cvat import read_cvat as read_cvat
    from omnibench.clips.formats.cvat import write_cvat as write_cvat
    from omnibench.clips.formats.mot import read_mot as read_mot
    from omnibench.clips.formats.mot import write_mot as write_mot
    from omnibench.clips.formats.native import read_native as read_native
    from omnibench.clips.formats.native import write_native as write_native
    from omnibench.clips.formats.options import ReadOptions as ReadOptions
else:
    __all__, __getattr__, __dir__ = attach(
        __name__, native="read_native write_native", mot="read_mot write_mot", cdnet="read_cdnet",
        coco="read_coco write_coco", cvat="read_cvat write_cvat", options="ReadOptions")
