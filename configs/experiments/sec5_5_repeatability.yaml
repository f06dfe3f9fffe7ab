# Section 5.5 (Table 5, Figs. 11-12): repeatability relative to the first frame of each group,
# 90 mm markers on the arm at 0 and 45 deg, 2-4 m every 0.2 m. The arm scatters by its
# repeatability (0.03 mm, 0.003 deg); the label records the commanded pose.
# (The paper: 22 groups of 100 images per position; here 1 group of 20 per position.)
name: sec5_5_repeatability
description: All four markers (90 mm), 2-4 m every 0.2 m, 0 and 45 deg, 20 frames per position.
paper: {section: "5.5", tables: [5]}
scene: scenes/paper_2048.yaml
markers:
  - {family: ring, id: 0, size_mm: 90}
  - {family: apriltag, id: 0, size_mm: 90}
  - {family: aruco, id: 1, size_mm: 90}
  - {family: checkerboard, size_mm: 90}
detectors: [ring, apriltag, aruco, checkerboard]
sweep:
  distance_m: {from: 2.0, to: 4.0, step: 0.2}
  yaw_deg: [0, 45]
frames_per_point: 20
groups: point
arm_repeatability: {translation_sigma_mm: 0.03, rotation_sigma_deg: 0.003}
seed: 55
