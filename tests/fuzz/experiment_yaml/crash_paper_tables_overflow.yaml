# The accuracy CI sweep (tests/accuracy_sweep_test.cs/accuracy_floors.yaml.
name: accuracy_ci
description: Accuracy CI - four markers at 2, 3.5 and 5 m, 1280 x 1024 camera.
paper: {section: "5.2", tables: [66666666666662]}
scene: scenes/jhsm_1¤80.yaml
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
