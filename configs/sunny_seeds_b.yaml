# The main job (configs/sunny.yaml) on a second, disjoint set of seeds: sunny 11-14, cloudy 15-18, everything
# else the same. Together the two show whether a verdict depends on the scenes drawn: no claim may hold in one
# and be refuted (does_not_hold) in the other (docs/robustness.md).
name: sunny_seeds_b
description: "[P] reproduction, second seed set, on synthetic sunny and cloudy scenes: proposed vs Con1-R/Con2-R/Con3-R, MOG2 and frame subtraction"
clips:
  - {synthetic: sunny, seed: 11}
  - {synthetic: sunny, seed: 12}
  - {synthetic: sunny, seed: 13}
  - {synthetic: sunny, seed: 14}
  - {synthetic: cloudy, seed: 15}
  - {synthetic: cloudy, seed: 16}
  - {synthetic: cloudy, seed: 17}
  - {synthetic: cloudy, seed: 18}
detectors:
  - name: proposed
  - name: con1
  - name: con2
  - name: con3
  - name: mog2
  - name: frame_difference
trackers:
  - name: paper_kalman
    detectors: [proposed]
  - name: sort
    detectors: [proposed]
evaluation:
  matching: centre_in_box
  bootstrap: 1000
report:
  formats: [html, md]
