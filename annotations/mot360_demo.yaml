# A real 360-degree equirectangular office clip; one annotated person who crosses the left/right seam.
manifest_version: 1
id: mot360_demo
description: MOT360 demo, 449 frames 1280x720 at 29.97 fps, equirectangular 360x180 degrees (non-square pixels), one annotated pedestrian crossing the seam
data_source: >-
  the MOT360 / App360 demo clip (Liu, Shen, Chen, ICCE 2018) with annotation from github.com/VitaAmbroz/360Tracking
  (MIT licence), folder code/annotation/dataset-demo/demo-annotation/
format: mot
path: ${OMNIBENCH_DATA}/mot360_demo
annotation: gt_mot.txt
frames: demo.mp4
projection: equirect
frame_size: [1280, 720]
camera: {}              # camera height unknown: ground distances stay unknown
class_map:
  "1": pedestrian       # MOT class 1
exhaustive: false       # other people in view are NOT labelled: no false-positive metrics
