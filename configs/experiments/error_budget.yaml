# The error budget: the lab preset's sources (configs/lab/paper_lab.yaml),
# all on, each alone off and each alone on, beside the ideal lab, on the paper's 2048 x 2048
# camera with its optics and sensor (scenes/paper_2048_physical.yaml). Ring, AprilTag and
# ArUco (90 mm) share one board carried with the paper's arm repeatability (0.03 mm,
# 0.003 deg); errors are measured against the arm-reported pose (what a lab can measure), so
# the hand-eye error counts. 16 conditions x 8 frames = 128 frames, plus 15 calibration views:
# 31m49s wall, 9m30s CPU with --threads 2 at load ~10 (docs/results/error_budget/).
#   build/ringsim sweep --config configs/experiments/error_budget.yaml --out out/error_budget
name: error_budget
description: Error budget of the lab preset, every source on, each alone off, each alone on; 2048 x 2048 physical camera, 90 mm markers at 2 and 3 m.
scene: scenes/paper_2048_physical.yaml
layout: together
markers:
  - {family: ring, id: 0, size_mm: 90, offset_mm: [-160, 0]}
  - {family: apriltag, id: 0, size_mm: 90, offset_mm: [0, 0]}
  - {family: aruco, id: 1, size_mm: 90, offset_mm: [170, 0]}
detectors: [ring, apriltag, aruco]
sweep:
  distance_m: [2.0, 3.0]
  yaw_deg: [0, 30]
frames_per_point: 2
arm_repeatability: {translation_sigma_mm: 0.03, rotation_sigma_deg: 0.003}
lab: ../lab/paper_lab.yaml
error_budget: true
seed: 13
