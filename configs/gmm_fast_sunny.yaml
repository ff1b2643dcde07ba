# gmm: fast against gmm: zivkovic on the main job's scenes (docs/gmm.md): the sunny clips of
# configs/sunny.yaml through the proposed detector with each GMM, both tracked by the paper's Kalman tracker.
name: gmm_fast_sunny
description: "proposed with the compiled Zivkovic GMM (gmm: fast) vs OpenCV MOG2 (gmm: zivkovic) on the sunny scenes"
clips:
  - synthetic: sunny
    seed: 1
  - synthetic: sunny
    seed: 2
detectors:
  - name: proposed
    label: proposed_zivkovic
    params: {gmm: zivkovic}
  - name: proposed
    label: proposed_fast
    params: {gmm: fast}
trackers:
  - name: paper_kalman
    detectors: [proposed_zivkovic, proposed_fast]
evaluation:
  matching: centre_in_box
  bootstrap: 1000
report:
  formats: [md]
