# Section 5.7.4 (Table 9): relative pose of two markers of one family on one board at 5-7 m,
# 300 mm apart horizontally; the left one is the reference in each frame (groups: frame).
name: sec5_7_4_distances
description: Pairs of ring markers 300 mm apart at 5, 6 and 7 m, relative pose within a frame.
paper: {section: "5.7.4", tables: [9]}
scene: scenes/paper_2048.yaml
layout: together
markers:
  - {family: ring, id: 0, size_mm: 90, offset_mm: [-150, 0]}
  - {family: ring, id: 0, size_mm: 90, offset_mm: [150, 0]}
detectors: [ring, {name: ring, preset: paper}]
sweep:
  distance_m: [5.0, 6.0, 7.0]
  yaw_deg: [0]
frames_per_point: 10
groups: frame
seed: 574
