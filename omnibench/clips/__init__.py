"""Clips: the clip model, frame sources, annotation formats, the camera of a clip, synthetic scenes."""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(
    __name__, model="Clip ClipInfo GroundTruthObject CANONICAL_CLASSES", loader="open_clip open_manifest open_source",
    camera="geometry_for calibration_for rotation_for converter_for fisheye_for fisheye_converter_for",
    sources="VideoSource ImageFolderSource ImageListSource")
