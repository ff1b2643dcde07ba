"""Camera geometry: lens models, dual-fisheye <-> ERP maps, ground distance, the periodic seam (spec §4)."""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(
    __name__,
    seam="Box wrap_x wrapped_dx iou iou_matrix centre_distance centre_distance_matrix centre_in_box align_to union_box",
    erp="erp_to_direction direction_to_erp erp_to_lonlat lonlat_to_erp",
    calibration="LensCalibration DualFisheyeCalibration", dualfisheye="ErpConverter fisheye_directions erp_to_fisheye",
    ground="GroundGeometry", perspective="PinholeCamera", fisheye="FisheyeCamera FisheyeConverter")
