# The main job: [P] Sec. V on synthetic intersection scenes under the paper's conditions, sunny and cloudy pooled
# as [P] pooled its two conditions (Sec. V-A: 400 objects per class in 110 min = 3.64 arrivals per class and
# minute, not crowded, no jams, vehicles <= 70 km/h; hard cast shadows, slow daylight drift, no cloud transits:
# those are configs/stress.yaml). Eight 60 s clips (sunny seeds 1-4, cloudy seeds 5-8) hold at least 150 moving
# objects within 25 m, enough for the claims to be decided (docs/robustness.md); configs/sunny_seeds_b.yaml is
# the same run on disjoint seeds. [P]'s four methods, MOG2 and frame subtraction, with the paper's Kalman
# tracker and a SORT baseline on the proposed detector (configs/baselines.yaml runs every OpenCV baseline).
name: sunny
description: "[P] reproduction on synthetic sunny and cloudy scenes: proposed vs Con1-R/Con2-R/Con3-R, MOG2 and frame subtraction"
clips:
  - {synthetic: sunny, seed: 1}
  - {synthetic: sunny, seed: 2}
  - {synthetic: sunny, seed: 3}
  - {synthetic: sunny, seed: 4}
  - {synthetic: cloudy, seed: 5}
  - {synthetic: cloudy, seed: 6}
  - {synthetic: cloudy, seed: 7}
  - {synthetic: cloudy, seed: 8}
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
