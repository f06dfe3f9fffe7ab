# Section 5.2 (Fig. 8, Table 2): "the printed multi-markers paper is slowly moved from 0.5 to
# 7.2 m"; recognition rate per distance, 67.5 mm markers, 2048 x 2048 camera focused at 3 m.
# The four markers share one board (2 x 2, 90 mm apart) that the arm carries on its rail
# (configs/trajectories/paper_rail.yaml: 0.5-7.2 m every 0.1 m, one frame per position).
# Ideal renderer: no defocus and no noise, so every marker is found over all of 0.5-7.2 m.
# With scenes/paper_2048_physical.yaml (f/4, focus at 3 m, sensor noise) the near frames
# carry a defocus blur of ~50 px at 0.5 m and cost over a CPU-minute each, too much for the
# published run; swap the scene to see the blur-limited range.
name: sec5_2_distance
description: All four markers (67.5 mm) on one board carried by the arm on its rail, 0.5-7.2 m every 0.1 m.
paper: {section: "5.2", tables: [2]}
scene: scenes/paper_2048.yaml
layout: together
markers:
  - {family: ring, id: 0, size_mm: 67.5, offset_mm: [-45, -45]}
  - {family: apriltag, id: 0, size_mm: 67.5, offset_mm: [45, -45]}
  - {family: aruco, id: 1, size_mm: 67.5, offset_mm: [-45, 45]}
  - {family: checkerboard, size_mm: 67.5, offset_mm: [45, 45]}
detectors: [ring, apriltag, aruco, checkerboard]
trajectory: ../trajectories/paper_rail.yaml
arm: {file: ../arms/ur5e.yaml}
frames_per_point: 1
groups: none
seed: 52
