# The main job: [P] Sec. V on synthetic cloudy intersection scenes under the paper's conditions (Sec. V-A
# traffic as in configs/sunny.yaml; no hard shadows, low contrast, slowly drifting illumination).
# Two 60 s clips (seeds 1 and 2) through the proposed method, the three reconstructed comparison
# methods and three OpenCV baselines (configs/baselines.yaml runs all of them), with the paper's Kalman
# tracker and a SORT baseline on the proposed detector.
name: cloudy
description: "[P] reproduction on synthetic cloudy scenes: proposed vs Con1-R/Con2-R/Con3-R and OpenCV baselines"
clips:
  - synthetic: cloudy
    seed: 1
  - synthetic: cloudy
    seed: 2
detectors:
  - name: proposed
  - name: con1
  - name: con2
  - name: con3
  - name: mog2
  - name: frame_difference
  - name: cnt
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
