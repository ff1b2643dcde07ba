# Stress conditions: everything harder than [P] Sec. V-A's sunny and cloudy videos, one short clip per
# condition, each clip named by its condition (per-condition rows in the report). `sunny` is the
# reference: sunny_clouds (sharp cloud-shadow transits, [P] Sec. III-A's robustness claim) and wind
# (camera sway) replay its traffic for the same seed; busy is the dense traffic the sunny preset had
# before it was calibrated; rain and dusk are the weather and light of [P] Sec. VI's future work.
# `omnibench list presets` describes each condition.
name: stress
description: "Stress conditions, one 20 s clip each: cloud transits, dense traffic, camera sway, rain, dusk"
clips:
  - synthetic: sunny
    id: reference-sunny
    seed: 1
    seconds: 20
  - synthetic: sunny_clouds
    id: stress-sunny_clouds
    seed: 1
    seconds: 20
  - synthetic: busy
    id: stress-busy
    seed: 1
    seconds: 20
  - synthetic: wind
    id: stress-wind
    seed: 1
    seconds: 20
  - synthetic: rain
    id: stress-rain
    seed: 1
    seconds: 20
  - synthetic: dusk
    id: stress-dusk
    seed: 1
    seconds: 20
detectors:
  - name: proposed
  - name: con1
  - name: con2
  - name: con3
  - name: mog2
trackers:
  - name: paper_kalman
    detectors: [proposed]
evaluation:
  matching: centre_in_box
  bootstrap: 200
report:
  formats: [html, md]
