# The 12-frame physical sweep of the sweep-speed work, the fixed input of its before/after measurements:
# the four markers (90 mm) on one board, the paper's 2048 x 2048 camera with its preset optics
# (f/4 thin-lens defocus focused at 3 m, Airy PSF, cos^4 vignetting) and CMV4000 sensor under
# 3000 lx, 2-4 m, two exposures, two frames each. Its CPU time, side by side with another binary:
#   /usr/bin/time -v build/ringsim sweep --config bench/configs/physical_sweep_12.yaml --out DIR
name: physical_sweep_12
description: Four markers (90 mm) on one board, physical 2048 x 2048 camera, 2-4 m, 1000 and 2000 us, 2 frames each.
scene: ../../configs/experiments/scenes/paper_2048_physical.yaml
layout: together
markers:
  - {family: ring, id: 0, size_mm: 90, offset_mm: [-60, -60]}
  - {family: apriltag, id: 0, size_mm: 90, offset_mm: [60, -60]}
  - {family: aruco, id: 1, size_mm: 90, offset_mm: [-60, 60]}
  - {family: checkerboard, size_mm: 90, offset_mm: [60, 60]}
detectors: [ring, apriltag, aruco, checkerboard]
sweep:
  distance_m: [2.0, 3.0, 4.0]
  exposure_us: [1000, 2000]
frames_per_point: 2
seed: 14
