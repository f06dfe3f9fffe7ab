# Section 5.4 (Table 4): time per image of each detector on 2048 x 2048 frames, 1-6 m.
# Wall time measured inside the sweep (one detector call per frame, one thread per frame).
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
frames_per_point: 3
seed: 54
