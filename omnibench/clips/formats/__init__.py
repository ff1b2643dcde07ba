"""Readers and writers of annotation formats (native, MOTChallenge, CDnet, COCO, CVAT).

The names below are the package's public face (imported from their modules on first use).
"""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(__name__, {
    "read_native": "native",
    "write_native": "native",
    "read_mot": "mot",
    "write_mot": "mot",
    "read_cdnet": "cdnet",
    "read_coco": "coco",
    "write_coco": "coco",
    "read_cvat": "cvat",
    "write_cvat": "cvat",
    "ReadOptions": "options",
})
