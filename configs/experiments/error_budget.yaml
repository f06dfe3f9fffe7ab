# The error budget: the lab preset's sources (configs/lab/paper_lab_budget.yaml: the paper lab
# preset and the arm's repeatability), all on and each alone on, beside the ideal lab, on the
# paper's 2048 x 2048 camera with its optics and sensor (scenes/paper_2048_physical.yaml).
# Ring, AprilTag and ArUco (90 mm) share one board; errors are measured against the
# arm-reported pose (what a lab can measure), so the hand-eye error counts. The conditions
# share frame seeds (validate/experiment.h), so each source's added error is a paired
# difference over frames with a bootstrap interval (docs/results/error_budget/README.md gives
# the pilot that sized frames_per_point, the runs and their CPU time). 13 conditions x 4
# points x frames_per_point frames, plus 15 calibration views:
#   nice build/ringsim sweep --config configs/experiments/error_budget.yaml \
#       --out out/error_budget --threads 2 [--shard K/N]
name: error_budget
description: Error budget of the lab preset, every source on and each alone on, with a bootstrap interval per source; 2048 x 2048 physical camera, 90 mm markers at 2 and 3 m.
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
frames_per_point: 4
lab: ../lab/paper_lab_budget.yaml
error_budget: true
error_budget_marginals: false
seed: 13
