# The claims of [P] under every reasonable reading (omnibench/paper/readings.py, docs/robustness_config.md): a
# small version of the main job (configs/sunny.yaml: [P] Sec. V-A conditions), re-scored under every re-scoring
# reading like any run, and run again under the three re-run readings, each a run of its own in readings/<id>/:
#   fps_25            the clips rendered at 25 fps for the same seconds ([P] processes online below 25 fps),
#   width_640         every detector at 640 px ([P] processes 640x480 frames, Sec. V-A),
#   tuned_thresholds  Con1-R..Con3-R tuned to the proposed method's detection rate on a calibration clip that is
#                     never scored (seed 901; the scored clips are seeds 1 and 2), then run with the tuned values.
# One sunny and one cloudy clip of 30 s (the main job's 60 s clips would make the 25 fps re-run alone about as long
# as the whole job). Cost: this config with 8 s clips and an 8 s calibration clip took 4 min 16 s on 2 workers of a
# machine shared with other work (load 5-7; 156 jobs); scaled by frames to these clips it is about 20 min under
# that load (shorter on idle cores; not measured). Most of it is the 25 fps re-run (37 %) and the 16 detectors of the
# calibration clip (38 %): a 30 s calibration clip saves about a fifth. More or longer clips tighten every interval.
name: robustness
description: "[P]'s claims under the declared readings: re-scored, at 25 fps, at 640 px, with tuned Con1-Con3"
clips:
  - synthetic: sunny
    seed: 1
    seconds: 30
  - synthetic: cloudy
    seed: 2
    seconds: 30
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
evaluation:
  matching: centre_in_box
  bootstrap: 1000
robustness:
  rescore: true
  readings: [fps_25, width_640, tuned_thresholds]
  calibration: {synthetic: sunny, seed: 901, seconds: 60}
  # Candidate thresholds: the default times 0.5, 0.7, 1, 1.4 and 2, a geometric band around it. How much of an
  # object a difference threshold keeps depends on the ratio of its contrast to the threshold, so equal ratios are
  # comparable steps. The low end stays above the noise: the difference of two frames has a noise sigma of about
  # 2.8 grey levels (sensor sigma 2), so 10-12 is about 4 sigma. The default is a candidate, so a method already at
  # the proposed method's rate keeps it (ties go to the default). readings.json lists every candidate's rate: a
  # winner at either end of the band says the band should be wider.
  tune:
    target: proposed
    methods:
      con1: {parameters: [frame_threshold, background_threshold], values: [12, 18, 25, 35, 50]}   # T_f = T_b = 25
      con2: {parameters: [difference_threshold, background_threshold], values: [10, 14, 20, 28, 40]}  # T = T_b = 20
      con3: {parameters: [delta], values: [12, 18, 25, 35, 50]}   # delta = 25
report:
  formats: [html, md]
