"""Clips: the clip model, frame sources, annotation formats, synthetic scenes."""
