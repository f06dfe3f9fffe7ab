# Section 5.7.2 (Table 7): mean error of relative positions for 67.5, 90 and 126 mm markers on
# the 1280 x 1024 camera: four positions, the first is the reference (groups: [size_mm]).
name: sec5_7_2_sizes
description: All four markers at 3 m, three sizes, four positions along x, 1280 x 1024 camera.
paper: {section: "5.7.2", tables: [7]}
scene: scenes/jhsm_1280.yaml
markers:
  - {family: ring, id: 0, size_mm: 90}
  - {family: apriltag, id: 0, size_mm: 90}
  - {family: aruco, id: 1, size_mm: 90}
  - {family: checkerboard, size_mm: 90}
detectors: [ring, apriltag, aruco, checkerboard]
sweep:
  size_mm: [67.5, 90, 126]
  distance_m: [3.0]
  offset_x_mm: [-240, -80, 80, 240]
frames_per_point: 3
groups: [size_mm]
seed: 572
