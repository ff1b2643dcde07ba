"""Synthetic 360-degree intersection scenes with exact ground truth."""
