"""Readers and writers of annotation formats (native, MOTChallenge, CDnet, COCO, CVAT)."""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(
    __name__, native="read_native write_native", mot="read_mot write_mot", cdnet="read_cdnet",
    coco="read_coco write_coco", cvat="read_cvat write_cvat", options="ReadOptions")
