# Section 5.5 (Table 5, Figs. 11-12): repeatability relative to the first frame of each group,
# 90 mm markers at 0 and 45 deg, 2-4 m every 0.2 m: the paper's trajectory
# (configs/trajectories/paper_repeatability.yaml: one group per distance and tilt) reached by
# the UR5e on its rail, whose repeatability (0.03 mm, 0.003 deg) moves the true pose; the
# label records the commanded pose. The four markers share one board.
# (The paper: 22 groups of 100 images; here 22 groups of 3 images.)
name: sec5_5_repeatability
description: All four markers (90 mm) on one board on the arm, 2-4 m every 0.2 m, 0 and 45 deg, 3 frames per group.
paper: {section: "5.5", tables: [5]}
scene: scenes/paper_2048.yaml
layout: together
markers:
  - {family: ring, id: 0, size_mm: 90, offset_mm: [-60, -60]}
  - {family: apriltag, id: 0, size_mm: 90, offset_mm: [60, -60]}
  - {family: aruco, id: 1, size_mm: 90, offset_mm: [-60, 60]}
  - {family: checkerboard, size_mm: 90, offset_mm: [60, 60]}
detectors: [ring, apriltag, aruco, checkerboard]
trajectory: ../trajectories/paper_repeatability.yaml
arm: {file: ../arms/ur5e.yaml}
frames_per_point: 3
seed: 55
