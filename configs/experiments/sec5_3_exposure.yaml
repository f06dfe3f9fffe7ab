# Section 5.3 (Table 3): the exposure range in which each marker is recognised, 100-6600 us.
name: sec5_3_exposure
description: All four markers (90 mm) at 2 m, exposure 100-6600 us.
paper: {section: "5.3", tables: [3]}
scene: scenes/paper_2048.yaml
markers:
  - {family: ring, id: 0, size_mm: 90}
  - {family: apriltag, id: 0, size_mm: 90}
  - {family: aruco, id: 1, size_mm: 90}
  - {family: checkerboard, size_mm: 90}
detectors: [ring, apriltag, aruco, checkerboard]
sweep:
  distance_m: [2.0]
  exposure_us: [100, 200, 400, 700, 1000, 1500, 2000, 2600, 3300, 3600, 3800, 4200, 5000, 5800, 6600]
frames_per_point: 3
seed: 53
