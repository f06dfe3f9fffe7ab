# Section 5.7.3 (Table 8): "we change the relative position of these markers on the printing
# paper. Then, we test the positioning accuracy of the four markers. We take 10 frames at each
# position for a total of 40 frames. The size of the marker used in the experiment is
# 90 x 90 mm. The subsequent experimental procedures and data processing is the same as in
# Section 5.7.2" (1280 x 1024 camera at 3 m, relative positions against the first).
# ringsim's four positions: the 2 x 2 board (markers 120 mm apart) shifted by one grid step
# in x, y or both, so that each marker takes each place of the layout in turn; every frame
# is compared with the first frame (position 1) for each marker.
name: sec5_7_3_positions
description: All four markers (90 mm) on a 2 x 2 board at 3 m, 1280 x 1024 camera, four positions, 10 frames each.
paper: {section: "5.7.3", tables: [8]}
scene: scenes/jhsm_1280.yaml
layout: together
markers:
  - {family: ring, id: 0, size_mm: 90, offset_mm: [-60, -60]}
  - {family: apriltag, id: 0, size_mm: 90, offset_mm: [60, -60]}
  - {family: aruco, id: 1, size_mm: 90, offset_mm: [-60, 60]}
  - {family: checkerboard, size_mm: 90, offset_mm: [60, 60]}
detectors: [ring, apriltag, aruco, checkerboard]
sweep:
  distance_m: [3.0]
  offset_y_mm: [0, -120]
  offset_x_mm: [0, -120]
frames_per_point: 10
groups: [distance_m]
arm_repeatability: {translation_sigma_mm: 0.03, rotation_sigma_deg: 0.003}
seed: 573
