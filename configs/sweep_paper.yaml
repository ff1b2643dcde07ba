# Operating curves of [P]'s comparison (docs/sweeps.md): the proposed method and Con1-R/Con2-R/Con3-R swept over
# the knobs that trade false positives against detections, on the main job's first sunny scene ([P] Sec. V-A
# conditions; configs/sunny.yaml, seed 1, 60 s at 10 fps, 1280x640). Each method's threshold of its
# foreground test times T_h (min_contour_length, [P] Sec. III-C): the T_h points of one threshold differ
# only in a back-end parameter and share one foreground pass. 44 points, 44 detect jobs in 17 passes;
# no tracker (the curves are the detectors'; `trackers: true` on an entry runs the trackers on its points).
# The swept entries do not run at their own defaults (each default is a grid point under another label).
name: sweep_paper
description: "DR-FP operating curves of proposed and Con1-R/Con2-R/Con3-R on the sunny scene (seed 1, 60 s)"
clips:
  - synthetic: sunny
    seed: 1
detectors:
  - name: proposed
  - name: con1
  - name: con2
  - name: con3
sweep:
  proposed:   # Tb, the GMM's squared-distance threshold ([P] Eq. 8's th, docs/reconstructions.md#gmm-background-model), x T_h
    grid: {var_threshold: [8, 12, 16, 24, 36], min_contour_length: [7, 15, 30, 60]}
  con1:       # T_b of the background difference (T_f stays 25) x T_h
    grid: {background_threshold: [15, 25, 40, 60], min_contour_length: [7, 30]}
  con2:       # T of the three-frame difference (T_b stays 20) x T_h
    grid: {difference_threshold: [10, 20, 30, 45], min_contour_length: [7, 30]}
  con3:       # the sensitivity delta x T_h
    grid: {delta: [15, 25, 40, 60], min_contour_length: [7, 30]}
evaluation:
  matching: centre_in_box
  bootstrap: 500
report:
  formats: [html, md]
