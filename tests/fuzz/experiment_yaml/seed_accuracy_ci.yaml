# The accuracy CI sweep (tests/accuracy_sweep_test.cc, ctest -L accuracy): all four markers,
# 90 mm, facing the 1280 x 1024 camera at 2, 3.5 and 5 m (inside Table 2's 1.7-5.8 m), three
# seeded frames per point: 36 frames, about two minutes on 2 cores. Floors: tests/accuracy_floors.yaml.
name: accuracy_ci
description: Accuracy CI - four markers at 2, 3.5 and 5 m, 1280 x 1024 camera.
paper: {section: "5.2", tables: [2]}
scene: scenes/jhsm_1280.yaml
markers:
  - {family: ring, id: 0, size_mm: 90}
  - {family: apriltag, id: 0, size_mm: 90}
  - {family: aruco, id: 1, size_mm: 90}
  - {family: checkerboard, size_mm: 90}
detectors: [ring, apriltag, aruco, checkerboard]
sweep:
  distance_m: [2.0, 3.5, 5.0]
frames_per_point: 3
seed: 2021
groups: point
