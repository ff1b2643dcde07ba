"""Clips: the clip model, frame sources, annotation formats, synthetic scenes.

The names below are the package's public face (imported from their modules on first use).
"""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(__name__, {
    "Clip": "model",
    "ClipInfo": "model",
    "GroundTruthObject": "model",
    "CANONICAL_CLASSES": "model",
    "open_clip": "loader",
    "open_manifest": "loader",
    "open_source": "loader",
    "geometry_for": "camera",
    "calibration_for": "camera",
    "rotation_for": "camera",
    "converter_for": "camera",
    "VideoSource": "sources",
    "ImageFolderSource": "sources",
    "ImageListSource": "sources",
})
