# Section 5.7.5 (Table 10): errors of angle estimates, all four markers (90 mm) on one board
# at 2 m, yaw 0-70 deg and roll 0-80 deg; 1 frame per point.
name: sec5_7_5_angles
description: All four markers (90 mm) on one board at 2 m, yaw 0-70 deg and roll 0-80 deg, 1 frame per point.
paper: {section: "5.7.5", tables: [10]}
scene: scenes/paper_2048.yaml
layout: together
markers:
  - {family: ring, id: 0, size_mm: 90, offset_mm: [-60, -60]}
  - {family: apriltag, id: 0, size_mm: 90, offset_mm: [60, -60]}
  - {family: aruco, id: 1, size_mm: 90, offset_mm: [-60, 60]}
  - {family: checkerboard, size_mm: 90, offset_mm: [60, 60]}
detectors: [ring, apriltag, aruco, checkerboard]
sweep:
  distance_m: [2.0]
  yaw_deg: {from: 0, to: 70, step: 10}
  roll_deg: [0, 20, 40, 60, 80]
frames_per_point: 1
arm_repeatability: {translation_sigma_mm: 0.03, rotation_sigma_deg: 0.003}
seed: 575
