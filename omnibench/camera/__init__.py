"""Camera geometry: lens models, dual-fisheye <-> ERP maps, ground distance, the periodic seam (``docs/reconstructions.md#front-end``)."""

from typing import TYPE_CHECKING

from omnibench._lazy import attach

if TYPE_CHECKING:  # the names attach() offers, for the type checker (tests/foundation/test_lazy_faces.py)
    from omnibench.camera.calibration import DualFisheyeCalibration as DualFisheyeCalibration
    from omnibench.camera.calibration import LensCalibration as LensCalibration
    from omnibench.camera.dualfisheye import ErpConverter as ErpConverter
    from omnibench.camera.dualfisheye import erp_to_fisheye as erp_to_fisheye
    from omnibench.camera.dualfisheye import fisheye_directions as fisheye_directions
    from omnibench.camera.erp import direction_to_erp as direction_to_erp
    from omnibench.camera.erp import erp_to_direction as erp_to_direction
    from omnibench.camera.erp import erp_to_lonlat as erp_to_lonlat
    from omnibench.camera.erp import lonlat_to_erp as lonlat_to_erp
    from omnibench.camera.fisheye import FisheyeCamera as FisheyeCamera
    from omnibench.camera.fisheye import FisheyeConverter as FisheyeConverter
    from omnibench.camera.ground import GroundGeometry as GroundGeometry
    from omnibench.camera.perspective import PinholeCamera as PinholeCamera
    from omnibench.camera.seam import Box as Box
    from omnibench.camera.seam import align_to as align_to
    from omnibench.camera.seam import centre_distance as centre_distance
    from omnibench.camera.seam import centre_distance_matrix as centre_distance_matrix
    from omnibench.camera.seam import centre_in_box as centre_in_box
    from omnibench.camera.seam import iou as iou
    from omnibench.camera.seam import iou_matrix as iou_matrix
    from omnibench.camera.seam import union_box as union_box
    from omnibench.camera.seam import wrap_x as wrap_x
    from omnibench.camera.seam import wrapped_dx as wrapped_dx
else:
    __all__, __getattr__, __dir__ = attach(
        __name__,
        seam="Box wrap_x wrapped_dx iou iou_matrix centre_distance centre_distance_matrix centre_in_box align_to "
             "union_box",
        erp="erp_to_direction direction_to_erp erp_to_lonlat lonlat_to_erp",
        calibration="LensCalibration DualFisheyeCalibration",
        dualfisheye="ErpConverter fisheye_directions erp_to_fisheye",
        ground="GroundGeometry", perspective="PinholeCamera", fisheye="FisheyeCamera FisheyeConverter")
