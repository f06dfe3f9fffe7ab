# Section 5.3 (Table 3): the effective range of the exposure time, 100-6600 us, all four
# markers (90 mm) on one board at 2 m under 3000 lx, the paper's camera with its preset optics
# and sensor. Two frames per exposure (the paper does not say how many).
name: sec5_3_exposure
description: All four markers (90 mm) on one board at 2 m, 3000 lx, exposure 100-6600 us, 2 frames each.
paper: {section: "5.3", tables: [3]}
scene: scenes/paper_2048_physical.yaml
layout: together
markers:
  - {family: ring, id: 0, size_mm: 90, offset_mm: [-60, -60]}
  - {family: apriltag, id: 0, size_mm: 90, offset_mm: [60, -60]}
  - {family: aruco, id: 1, size_mm: 90, offset_mm: [-60, 60]}
  - {family: checkerboard, size_mm: 90, offset_mm: [60, 60]}
detectors: [ring, apriltag, aruco, checkerboard]
sweep:
  distance_m: [2.0]
  exposure_us: [100, 200, 400, 700, 1000, 1500, 2000, 2600, 3300, 3600, 3800, 4200, 5000, 5800, 6600]
frames_per_point: 2
seed: 53
