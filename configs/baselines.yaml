# Every OpenCV baseline and the detectors of the related papers ([S1] block motion vectors, [S2] ego-motion
# compensation + MoG, [S3] Horn-Schunck flow) beside the proposed method, on one synthetic sunny clip.
# Slower than the main job: GSOC, LSBP, GMG and the flow detectors cost 60-250 ms per 1280x640 frame.
name: baselines
description: "proposed vs all OpenCV background subtractors and the [S1]-[S3] detectors, one sunny clip"
clips:
  - synthetic: sunny
    seed: 1
detectors:
  - name: proposed
  - name: mog2
  - name: knn
  - name: mog
  - name: gmg
  - name: cnt
  - name: gsoc
  - name: lsbp
  - name: frame_difference
  - name: s1_block_motion
  - name: s2_egomotion_mog
  - name: s3_horn_schunck
trackers:
  - name: paper_kalman
    detectors: [proposed]
