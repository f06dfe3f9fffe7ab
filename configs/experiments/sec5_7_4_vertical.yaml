# Section 5.7.4 (Table 9, vertical rows): positioning at greater distances, the relative pose of
# two markers of the same kind at different depths. "In the vertical direction, the marker
# closer to the camera is used as the initial pose in the image, and then the relative pose of
# other markers is solved."
# Pairs of each of the four markers (90 mm), one 500 mm nearer the camera than the other
# (offset_mm z, along the board normal), in columns 300 mm apart; the nearer marker of a pair
# is listed first, so it is the group's reference. The board centre is at 5, 6 and 7 m; ten
# frames per distance (paper: 100).
name: sec5_7_4_vertical
description: Pairs of each marker (90 mm) 500 mm apart in depth at 5, 6 and 7 m, relative pose of the farther to the nearer within a frame, 10 frames each.
paper: {section: "5.7.4", tables: [9]}
scene: scenes/paper_2048.yaml
layout: together
markers:
  - {family: ring, id: 0, size_mm: 90, offset_mm: [-450, -120, 250]}
  - {family: ring, id: 0, size_mm: 90, offset_mm: [-450, 120, -250]}
  - {family: apriltag, id: 0, size_mm: 90, offset_mm: [-150, -120, 250]}
  - {family: apriltag, id: 0, size_mm: 90, offset_mm: [-150, 120, -250]}
  - {family: aruco, id: 1, size_mm: 90, offset_mm: [150, -120, 250]}
  - {family: aruco, id: 1, size_mm: 90, offset_mm: [150, 120, -250]}
  - {family: checkerboard, size_mm: 90, offset_mm: [450, -120, 250]}
  - {family: checkerboard, size_mm: 90, offset_mm: [450, 120, -250]}
# Two boards per frame: the checkerboard detector searches again after painting out the first
# (max_boards; OpenCV's findChessboardCorners finds one board per call).
detectors: [ring, apriltag, aruco, {name: checkerboard, options: {max_boards: 2}}]
sweep:
  distance_m: [5.0, 6.0, 7.0]
  yaw_deg: [0]
frames_per_point: 10
groups: frame
seed: 575
