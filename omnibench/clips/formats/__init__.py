"""Readers and writers of annotation formats (native, MOTChallenge, CDnet, COCO, CVAT)."""
