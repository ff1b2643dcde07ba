# CDnet 2012/2014 "baseline/highway": static camera over a highway, vehicles only, per-pixel ground truth.
manifest_version: 1
id: cdnet_highway
description: CDnet baseline/highway, 1700 frames 320x240, static perspective camera, vehicles (per-pixel labels, ROI, temporal ROI 470-1700)
data_source: >-
  the CDnet dataset "baseline/highway" (Goyette et al. 2012; Wang et al. 2014, changedetection.net; research use, cite
  those papers), as committed in github.com/ZZZZZZZJJHHH/FrameDifference folder highway/
format: cdnet
path: ${OMNIBENCH_DATA}/cdnet_highway
projection: perspective
frame_size: [320, 240]
# fps is not recorded in this copy: 30 is a nominal rate, used only for time axes (the trackers count in frames).
fps: 30
camera: {}              # height and focal length unknown: ground distances stay unknown
class_map:
  "255": vehicle        # the CDnet motion label; highway movers are vehicles
exhaustive: true        # every moving pixel is labelled
min_object_area_px: 25  # motion components smaller than this are fragments, not vehicles
