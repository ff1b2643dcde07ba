# Real footage: CDnet 2012/2014 "baseline/highway" (static perspective camera, vehicles, per-pixel ground truth).
# Scores the proposed method and OpenCV's MOG2 per pixel (CDnet formulas over the temporal ROI 470-1700) and per
# object (vehicles derived from the connected components of the motion label; no identities, so no tracking metrics;
# no camera calibration, so no distance bins). Needs OMNIBENCH_DATA (for example ../shared/data).
name: cdnet_highway
description: "Proposed vs MOG2 on CDnet baseline/highway (per-pixel and object-level, vehicles)"
clips:
  - manifest: ../annotations/cdnet_highway.yaml
detectors:
  - name: proposed
  - name: mog2
evaluation:
  matching: centre_in_box
  classes: [vehicle]
  warmup_frames: 0        # the temporal ROI already leaves out the first 469 background-learning frames
  bootstrap: 200
report:
  formats: [html, md]
