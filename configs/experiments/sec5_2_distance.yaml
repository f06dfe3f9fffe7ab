# Section 5.2 (Fig. 8, Table 2): "the printed multi-markers paper is slowly moved from 0.5 to
# 7.2 m"; recognition rate per distance, 67.5 mm markers, 2048 x 2048 camera focused at 3 m.
# The four markers share one board (2 x 2, 90 mm apart) that the arm carries on its rail
# (configs/trajectories/paper_rail.yaml: 0.5-7.2 m every 0.1 m, one frame per position).
# The physical camera (scenes/paper_2048_physical.yaml: f/4 thin-lens defocus focused at 3 m,
# Airy PSF, cos^4 vignetting, CMV4000 sensor noise, 3000 lx, 2 ms): the blur disk is ~47 px
# at 0.5 m, ~9.5 px at 1.5 m, < 3 px over 2.2-7.2 m... (c = 9.47 px * |z - 3| / z). Near frames
# use the renderer's defocus policy (render/renderer.cc): ~30 CPU-s at 0.5 m, the whole sweep
# ~10 CPU-minutes on 2 cores. With scenes/paper_2048.yaml (ideal renderer: no defocus, no
# noise) every marker is found over all of 0.5-7.2 m.
name: sec5_2_distance
description: All four markers (67.5 mm) on one board carried by the arm on its rail, 0.5-7.2 m every 0.1 m.
paper: {section: "5.2", tables: [2]}
scene: scenes/paper_2048_physical.yaml
layout: together
markers:
  - {family: ring, id: 0, size_mm: 67.5, offset_mm: [-45, -45]}
  - {family: apriltag, id: 0, size_mm: 67.5, offset_mm: [45, -45]}
  - {family: aruco, id: 1, size_mm: 67.5, offset_mm: [-45, 45]}
  - {family: checkerboard, size_mm: 67.5, offset_mm: [45, 45]}
# The checkerboard is left out of the published physical run: OpenCV's findChessboardCorners
# (classic, adaptive threshold) spends 58-88 s on the 0.5 m frame and ~400 s on each of the
# 4.4 and 4.7 m frames of this camera (sensor noise, blur), which did not fit the machine.
# Its board is still rendered; add "checkerboard" here to measure its range.
detectors: [ring, apriltag, aruco]
trajectory: ../trajectories/paper_rail.yaml
arm: {file: ../arms/ur5e.yaml}
frames_per_point: 1
groups: none
seed: 52
