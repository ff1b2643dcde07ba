"""Synthetic 360-degree intersection scenes with exact ground truth."""

from typing import TYPE_CHECKING

from omnibench._lazy import attach

if TYPE_CHECKING:  # the names attach() offers, for the type checker (tests/foundation/test_lazy_faces.py)
    from omnibench.clips.synth.generate import GENERATOR_VERSION as GENERATOR_VERSION
    from omnibench.clips.synth.generate import generate_clip as generate_clip
    from omnibench.clips.synth.presets import PRESETS as PRESETS
    from omnibench.clips.synth.presets import describe as describe
    from omnibench.clips.synth.presets import scene_for as scene_for
else:
    __all__, __getattr__, __dir__ = attach(__name__, presets="PRESETS describe scene_for",
                                           generate="generate_clip GENERATOR_VERSION")
