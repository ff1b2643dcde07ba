"""Camera geometry: lens models, dual-fisheye <-> ERP maps, ground distance, the periodic seam (spec §4).

The names below are the package's public face (imported from their modules on first use).
"""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(__name__, {
    "Box": "seam",
    "wrap_x": "seam",
    "wrapped_dx": "seam",
    "iou": "seam",
    "iou_matrix": "seam",
    "centre_distance": "seam",
    "centre_distance_matrix": "seam",
    "centre_in_box": "seam",
    "align_to": "seam",
    "union_box": "seam",
    "erp_to_direction": "erp",
    "direction_to_erp": "erp",
    "erp_to_lonlat": "erp",
    "lonlat_to_erp": "erp",
    "LensCalibration": "calibration",
    "DualFisheyeCalibration": "calibration",
    "ErpConverter": "dualfisheye",
    "fisheye_directions": "dualfisheye",
    "erp_to_fisheye": "dualfisheye",
    "GroundGeometry": "ground",
    "PinholeCamera": "perspective",
})
