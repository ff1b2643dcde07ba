"""Synthetic 360-degree intersection scenes with exact ground truth.

The names below are the package's public face (imported from their modules on first use).
"""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(__name__, {
    "PRESETS": "presets",
    "describe": "presets",
    "scene_for": "presets",
    "generate_clip": "generate",
    "GENERATOR_VERSION": "generate",
})
