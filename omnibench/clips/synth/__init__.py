"""Synthetic 360-degree intersection scenes with exact ground truth."""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(__name__, presets="PRESETS describe scene_for",
                                       generate="generate_clip GENERATOR_VERSION")
