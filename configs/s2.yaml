# [S2] (the aerial-robot paper) Sec. IV on synthetic clips: its vehicle / non-vehicle SVM between the
# ego-motion detector and the Kalman tracker, and track success without and with it on a still camera
# (the sunny scene) and a moving one (the shaky preset: the same traffic on a vibrating mount).
# Smaller than [S2]'s three videos per camera: two 12 s clips per camera at 512x256, processed at 640x320
# (docs/s2.md: about 8 minutes on a busy 2-core machine from an empty cache).
# The classifier is trained and tested on clips of its own seeds, never scored (a test checks it).
name: s2
description: "[S2] Sec. IV: classifier accuracy and track success, still and moving camera"
clips:
  - {synthetic: sunny, id: still-1, seed: 101, seconds: 12, size: 512x256}
  - {synthetic: sunny, id: still-2, seed: 102, seconds: 12, size: 512x256}
  - {synthetic: shaky, id: moving-1, seed: 101, seconds: 12, size: 512x256}
  - {synthetic: shaky, id: moving-2, seed: 102, seconds: 12, size: 512x256}
detectors:
  - name: s2_egomotion_mog
    label: s2
    params: {processing_width: 640}
  - name: frame_difference
    params: {processing_width: 640}
classifiers:
  - name: s2_svm
    label: s2_svm
    detector: s2
    train:
      - {synthetic: sunny, seed: 201, seconds: 12, size: 512x256}
      - {synthetic: shaky, seed: 202, seconds: 12, size: 512x256}
    test:
      - {synthetic: sunny, seed: 301, seconds: 12, size: 512x256}
      - {synthetic: shaky, seed: 302, seconds: 12, size: 512x256}
trackers:
  - name: paper_kalman
    detectors: [s2, s2_svm]
s2:
  still: [still-1, still-2]
  moving: [moving-1, moving-2]
  without_classifier: s2+paper_kalman
  with_classifier: s2_svm+paper_kalman
evaluation:
  bootstrap: 200
  warmup_frames: 30
report:
  formats: [html, md]
