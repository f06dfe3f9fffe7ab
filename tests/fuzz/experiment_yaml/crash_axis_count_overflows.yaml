# Quickstart: all four markers (90 mm) at 1-3 m, facing the camera and turned 30 deg about
# the camera's y axis, on the paper's 1280 x 1024 camera. 48 frames; a few minutes on 2 cores.
#   build/ringsim sweep --config configs/experiments/quickstart.yaml --out out/quickstart
name: quickstart
description: All four markers, 1-3 m, 0 and 30 deg yaw, 1280 x 1024 camera.
paper: {section: "5.2", tables: [2]}
scene: scenes/jhsm_1280.yaml
markers:
  - {family: ring, id: 0, size_mm: 90}
  - {family: apriltag, id: 0, size_mm: 90}
  - {family: aruco, id: 1, size_mm: 90}
  - {family: checkerboard, size_mm: 90}
detectors: [ring, apriltag, aruco, checkerboard]
sweep:
  distance_m: [1.0, 2.0, 3.0]
  exposure_us: {from: 0, to: 1e300, step: 10}
frames_per_point: 2
seed: 1
groups: point
