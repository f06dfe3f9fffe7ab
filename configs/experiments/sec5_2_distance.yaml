# Section 5.2 (Fig. 8, Table 2): recognition rate vs distance 0.5-7.2 m, 67.5 mm markers, the
# 2048 x 2048 camera focused at 3 m (its preset's focus_distance_m).
name: sec5_2_distance
description: All four markers (67.5 mm), 0.5-7.2 m in 0.1 m steps, 2048 x 2048 camera focused at 3 m.
paper: {section: "5.2", tables: [2, 4]}
scene: scenes/paper_2048.yaml
markers:
  - {family: ring, id: 0, size_mm: 67.5}
  - {family: apriltag, id: 0, size_mm: 67.5}
  - {family: aruco, id: 1, size_mm: 67.5}
  - {family: checkerboard, size_mm: 67.5}
detectors: [ring, apriltag, aruco, checkerboard]
sweep:
  distance_m: {from: 0.5, to: 7.2, step: 0.1}
frames_per_point: 3
seed: 52
