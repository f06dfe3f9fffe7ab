# Golden sweep of tests/typed_io_golden_test.cc (README.md beside this file): a physical camera
# (optics, sensor), the arm, two markers on one board, a lab source, an error budget, saved
# images (labels), so that every label key and every summary section a sweep writes is there.
name: typed_io_physical_arm
description: Golden sweep - ring and AprilTag on one board, 640 x 640 physical window, arm, print scale.
scene: ../../../configs/experiments/scenes/paper_640_window_physical.yaml
layout: together
markers:
  - {family: ring, id: 0, size_mm: 90, offset_mm: [-60, 0]}
  - {family: apriltag, id: 0, size_mm: 60, offset_mm: [60, 0]}
detectors: [ring, ring_paper, apriltag]
sweep:
  distance_m: [1.2, 1.6]
  yaw_deg: [20]
frames_per_point: 1
groups: [yaw_deg]
arm: {file: ../../../configs/arms/ur5e.yaml}
lab: {print_scale: {error: 0.002}}
error_budget: true
save_images: true
seed: 14
