"""Evaluation: matching, detection rate vs distance, false positives, pixel and MOT metrics, timing."""
