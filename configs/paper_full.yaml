# The paper's scale ([P] Sec. V-A: 110 minutes of video per condition, about 400 objects per class): [P]'s four
# methods, MOG2 and frame difference, and [P]'s tracker. Long clips are split into 2-minute chunks with a 100-frame
# warm-up each. Disk: the packed frame store keeps a sunny or cloudy minute in 16-30 MB at 1280x640 and 10 fps
# (docs/frames.md), a few GB for both 110-minute clips under $OMNIBENCH_CACHE. Runs on the local pool
# (`omnibench run configs/paper_full.yaml`), or on a dask cluster with `--executor dask --address tcp://HOST:PORT`
# (docs/cluster.md: every worker must reach the cache). On 2 cores, measured on slices of 5, 10 and 20 simulated
# minutes and extrapolated (docs/scale.md): about 1 h 40 min, 14 GB of cache and run directory, under 3 GB of memory.
name: paper_full
description: "[P] Sec. V at full scale: 110 min sunny + 110 min cloudy"
clips:
  - synthetic: paper
    id: paper-sunny
    seed: 1
  - synthetic: scenes/paper_cloudy.yaml
    id: paper-cloudy
    seed: 2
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
executor:
  chunk_frames: 1200
  chunk_warmup_frames: 100
