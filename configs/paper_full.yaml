# The paper's scale ([P] Sec. V-A: 110 minutes of video per condition, about 400 objects per class),
# meant for a cluster: point executor.address at a running dask scheduler, or drop it to start a
# LocalCluster. Long clips are split into 2-minute chunks with a 100-frame warm-up each.
# Disk: the lossless synthetic frames take 2.5 MB each, about 151 GiB per 110-minute clip at 1280x640
# (two clips: ~302 GiB under $OMNIBENCH_CACHE, which every worker must reach). Generation refuses, in
# one line, a clip that does not fit; a scene with `sensor: {lossy: true}` stores MPEG-4 instead.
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
trackers:
  - name: paper_kalman
    detectors: [proposed]
executor:
  kind: dask
  address: ${OMNIBENCH_DASK_ADDRESS:-}
  chunk_frames: 1200
  chunk_warmup_frames: 100
