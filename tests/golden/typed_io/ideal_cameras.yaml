# Golden sweep of tests/typed_io_golden_test.cc (README.md beside this file): the ideal camera,
# a camera axis of two presets, four families one per frame, saved images (labels).
name: typed_io_ideal_cameras
description: Golden sweep - four markers, two camera presets, ideal render.
scene: ../../../configs/experiments/scenes/jhsm_640.yaml
markers:
  - {family: ring, id: 0, size_mm: 90}
  - {family: apriltag, id: 0, size_mm: 90}
  - {family: aruco, id: 1, size_mm: 90}
  - {family: checkerboard, size_mm: 90}
detectors: [ring, apriltag, aruco, checkerboard]
sweep:
  camera: [jhsm130bs_640x480, jhsm130bs_1280x1024]
  distance_m: [1.5]
  pitch_deg: [0, 25]
frames_per_point: 1
save_images: true
groups: [camera]
seed: 7
