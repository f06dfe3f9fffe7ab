# Section 5.7.5 (Table 10): angle estimates against the arm, yaw 0-70 deg (about the camera's
# y axis) and roll 0-80 deg (about z), 90 mm markers at 2 m.
name: sec5_7_5_angles
description: All four markers (90 mm) at 2 m, yaw 0-70 deg and roll 0-80 deg.
paper: {section: "5.7.5", tables: [10]}
scene: scenes/paper_2048.yaml
markers:
  - {family: ring, id: 0, size_mm: 90}
  - {family: apriltag, id: 0, size_mm: 90}
  - {family: aruco, id: 1, size_mm: 90}
  - {family: checkerboard, size_mm: 90}
detectors: [ring, apriltag, aruco, checkerboard]
sweep:
  distance_m: [2.0]
  yaw_deg: {from: 0, to: 70, step: 10}
  roll_deg: [0, 20, 40, 60, 80]
frames_per_point: 2
arm_repeatability: {translation_sigma_mm: 0.03, rotation_sigma_deg: 0.003}
seed: 575
