# 24 frames of one ArUco marker (DICT_4X4_50 id 3, 90 mm) at 0.6-1.5 m, turned 0-45 deg
# about the camera's y axis and rolled 0 or 40 deg, for the user-detector routes
# (python/tests/test_user_detectors.py): the built-in aruco beside the example detector of
# examples/opencv_aruco. The tests add the command and the Python callable.
name: user_detector_aruco
description: One ArUco marker, 0.6-1.5 m, 0-45 deg yaw, 0 and 40 deg roll, 640 x 480.
scene: scene.yaml
markers:
  - {family: aruco, id: 3, size_mm: 90}
detectors: [aruco]
sweep:
  distance_m: [0.6, 0.9, 1.2, 1.5]
  yaw_deg: [0, 25, 45]
  roll_deg: [0, 40]
frames_per_point: 1
seed: 7
groups: point
