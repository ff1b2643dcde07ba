# The sunny scene seen by one downward fisheye lens on the THETA's pole (docs/fisheye.md):
# 180-degree equidistant lens, 1024 x 1024 frames, 8 m up, looking straight down, image "up" towards
# the intersection centre. Same traffic as `sunny` for the same seed.
base: sunny
name: sunny_fisheye
rig:
  kind: fisheye
  model: equidistant
  fov_deg: 180.0
  image_size: [1024, 1024]
  height_m: 8.0
  tilt_deg: 0.0
