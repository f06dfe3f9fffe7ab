# Section 5.7.4 (Table 9): positioning at greater distances, the relative pose of two markers
# of the same kind within a frame. "In the horizontal direction, we use the left marker as the
# initial pose ... Then, we calculate the relative pose of the horizontal right marker."
# Pairs of each of the four markers (90 mm), 300 mm apart horizontally, at 5, 6 and 7 m,
# ten frames per distance (paper: 100). The vertical case (markers at different depths) is
# sec5_7_4_vertical.yaml.
name: sec5_7_4_distances
description: Pairs of each marker (90 mm) 300 mm apart at 5, 6 and 7 m, relative pose within a frame, 10 frames each.
paper: {section: "5.7.4", tables: [9]}
scene: scenes/paper_2048.yaml
layout: together
markers:
  - {family: ring, id: 0, size_mm: 90, offset_mm: [-150, -300]}
  - {family: ring, id: 0, size_mm: 90, offset_mm: [150, -300]}
  - {family: apriltag, id: 0, size_mm: 90, offset_mm: [-150, -100]}
  - {family: apriltag, id: 0, size_mm: 90, offset_mm: [150, -100]}
  - {family: aruco, id: 1, size_mm: 90, offset_mm: [-150, 100]}
  - {family: aruco, id: 1, size_mm: 90, offset_mm: [150, 100]}
  - {family: checkerboard, size_mm: 90, offset_mm: [-150, 300]}
  - {family: checkerboard, size_mm: 90, offset_mm: [150, 300]}
# Two boards per frame: the checkerboard detector searches again after painting out the first
# (max_boards; OpenCV's findChessboardCorners finds one board per call).
detectors: [ring, apriltag, aruco, {name: checkerboard, options: {max_boards: 2}}]
sweep:
  distance_m: [5.0, 6.0, 7.0]
  yaw_deg: [0]
frames_per_point: 10
groups: frame
seed: 574
