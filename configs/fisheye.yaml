# A short sunny clip seen by one downward fisheye lens 8 m up (docs/fisheye.md): the frames go to
# the detectors as they are (a perspective clip with a camera.fisheye block); ground distances come from the
# renderer, and from omnibench/camera/fisheye.py for boxes without one. Kept cheap: 30 s at 768 x 768.
name: fisheye
clips:
  - synthetic: scenes/sunny_fisheye.yaml
    seed: 1
    seconds: 30
    size: 768x768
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
