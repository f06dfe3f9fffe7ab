# Section 5.4 (Table 4): detection time per 2048 x 2048 image, all four markers (67.5 mm),
# 1-6 m, one frame per marker and distance. ringsim times its own detectors on this machine
# (thread CPU shared with other jobs), not the paper's implementations.
name: sec5_4_speed
description: Detection time per 2048 x 2048 image, all four markers (67.5 mm), 1-6 m.
paper: {section: "5.4", tables: [4]}
scene: scenes/paper_2048.yaml
markers:
  - {family: ring, id: 0, size_mm: 67.5}
  - {family: apriltag, id: 0, size_mm: 67.5}
  - {family: aruco, id: 1, size_mm: 67.5}
  - {family: checkerboard, size_mm: 67.5}
detectors: [ring, apriltag, aruco, checkerboard]
sweep:
  distance_m: [1, 2, 3, 4, 5, 6]
frames_per_point: 1
seed: 54
