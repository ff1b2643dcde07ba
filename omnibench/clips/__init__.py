"""Clips: the clip model, frame sources, annotation formats, the camera of a clip, synthetic scenes."""

from typing import TYPE_CHECKING

from omnibench._lazy import attach

if TYPE_CHECKING:  # the names attach() offers, for the type checker (tests/foundation/test_lazy_faces.py)
    from omnibench.clips.camera import calibration_for as calibration_for
    from omnibench.clips.camera import converter_for as converter_for
    from omnibench.clips.camera import fisheye_converter_for as fisheye_converter_for
    from omnibench.clips.camera import fisheye_for as fisheye_for
    from omnibench.clips.camera import geometry_for as geometry_for
    from omnibench.clips.camera import rotation_for as rotation_for
    from omnibench.clips.loader import open_clip as open_clip
    from omnibench.clips.loader import open_manifest as open_manifest
    from omnibench.clips.loader import open_source as open_source
    from omnibench.clips.model import CANONICAL_CLASSES as CANONICAL_CLASSES
    from omnibench.clips.model import Clip as Clip
    from omnibench.clips.model import ClipInfo as ClipInfo
    from omnibench.clips.model import GroundTruthObject as GroundTruthObject
    from omnibench.clips.sources import ImageFolderSource as ImageFolderSource
    from omnibench.clips.sources import ImageListSource as ImageListSource
    from omnibench.clips.sources import VideoSource as VideoSource
else:
    __all__, __getattr__, __dir__ = attach(
        __name__, model="Clip ClipInfo GroundTruthObject CANONICAL_CLASSES",
        loader="open_clip open_manifest open_source",
        camera="geometry_for calibration_for rotation_for converter_for fisheye_for fisheye_converter_for",
        sources="VideoSource ImageFolderSource ImageListSource")
