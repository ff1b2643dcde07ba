# The operating-curve sweep at a larger scale, for a dask cluster (docs/sweeps.md): four 60 s scenes under [P]
# Sec. V-A conditions (sunny and cloudy, two seeds each) and a denser sweep than configs/sweep_paper.yaml,
# with the GMM's shadow test, Con3-R's background model and the back end's morphology besides the thresholds.
# 336 points, 1344 detect jobs in 392 passes: grid points that differ only in T_h or m share one foreground pass
# (proposed: 14 passes per clip for its 168 points), con1's Latin-hypercube points each need their own.
# Point executor.address at a running scheduler (OMNIBENCH_DASK_ADDRESS) or leave it empty for a LocalCluster.
name: sweep_cluster
description: "Dense DR-FP operating curves of proposed and Con1-R/Con2-R/Con3-R on sunny and cloudy scenes"
clips:
  - synthetic: sunny
    seed: 1
  - synthetic: sunny
    seed: 2
  - synthetic: cloudy
    seed: 1
  - synthetic: cloudy
    seed: 2
detectors:
  - name: proposed
  - name: con1
  - name: con2
  - name: con3
sweep:
  proposed:   # Tb x shadows x T_h x m: 7 x 2 x 6 x 2 = 168 points
    grid:
      var_threshold: [6, 8, 12, 16, 24, 36, 54]
      detect_shadows: [false, true]
      min_contour_length: [7, 15, 30, 45, 60, 90]
      morph_iterations: [1, 2]
  con1:       # both thresholds and the update rate, sampled: 48 points
    sample: latin_hypercube
    points: 48
    seed: 20
    space:
      background_threshold: {low: 10, high: 80}
      frame_threshold: {low: 10, high: 80}
      update_rate: {low: 0.005, high: 0.2, log: true}
  con2:       # T x T_b x T_h: 6 x 4 x 3 = 72 points
    grid:
      difference_threshold: [8, 12, 20, 30, 45, 60]
      background_threshold: [12, 20, 35, 50]
      min_contour_length: [7, 30, 60]
  con3:       # delta x model x T_h: 6 x 2 x 4 = 48 points
    grid:
      delta: [10, 15, 25, 40, 60, 80]
      model: [mean, running]
      min_contour_length: [7, 15, 30, 60]
evaluation:
  matching: centre_in_box
  bootstrap: 1000
report:
  formats: [html, md]
executor:
  kind: dask
  address: ${OMNIBENCH_DASK_ADDRESS:-}
