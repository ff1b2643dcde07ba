# Real 360-degree footage: the MOT360 demo clip (equirectangular 1280x720, 29.97 fps) with one annotated pedestrian
# whose box crosses the left/right seam in 14 frames. The annotation is NOT exhaustive (other people are not
# labelled), so only recall, localisation and tracking of that person are scored, never false positives.
# Needs OMNIBENCH_DATA (for example ../shared/data).
name: mot360_demo
description: "Proposed vs MOG2 on the real MOT360 equirectangular demo clip (one pedestrian across the seam)"
clips:
  - manifest: ../annotations/mot360_demo.yaml
detectors:
  - name: proposed
  - name: mog2
trackers:
  - name: paper_kalman
    detectors: [proposed]
evaluation:
  matching: centre_in_box
  classes: [pedestrian]
  warmup_frames: 30
  bootstrap: 200
report:
  formats: [html, md]
