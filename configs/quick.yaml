# CI smoke run: one short synthetic sunny clip, the proposed method and one baseline, the paper's tracker.
name: quick
clips:
  - synthetic: sunny
    seed: 1
    seconds: 12
detectors:
  - name: proposed
  - name: mog2
trackers:
  - name: paper_kalman
    detectors: [proposed]
evaluation:
  bootstrap: 200
  warmup_frames: 30
report:
  formats: [html, md]
