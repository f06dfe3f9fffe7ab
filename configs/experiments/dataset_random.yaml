# A randomised, labelled dataset of all four families for training and testing detectors:
# 1000 frames, each with 1-3 of the markers below at a random pose (0.6-3 m, tilted up to
# 60 deg, any roll, never overlapping), under random light, exposure, focus, aperture and
# motion, on one of the JHSM130Bs camera's two settings, with the EXR the exports need:
#   build/ringsim sweep --config configs/experiments/dataset_random.yaml --out out/dataset_random
#   build/ringsim export --format bop --dataset out/dataset_random --out out/dataset_random_bop
# Shards (--shard K/N) export together: ringsim export --dataset SHARD_0 SHARD_1 ...
# Behind the markers a photo plane (one of Debian's wallpapers or OpenCV's sample images,
# installed by scripts/install_deps.sh); 0-3 photo-textured distractor planes in front of and
# beside them, half of them over a marker (it is occluded: the labels' masks and keypoint
# visibility say so).
name: dataset_random
description: Randomised scenes of all families (pose, light, exposure, defocus, motion, camera) over photo backgrounds with distractors.
scene: scenes/dataset_random_640.yaml
layout: together
markers:
  - {family: ring, id: 0, size_mm: 90}
  - {family: apriltag, id: 0, size_mm: 90}
  - {family: aruco, id: 1, size_mm: 90}
  - {family: checkerboard, size_mm: 90}
detectors: [ring, apriltag, aruco, checkerboard]
randomize:
  markers_per_frame: [1, 3]
  pose:
    distance_m: [0.6, 3.0]
    position_in_view: 0.9
    tilt_deg: [0, 60]
    roll_deg: [-180, 180]
    min_visible_fraction: 0.9
    min_gap_px: 4
  light: {illuminance_lux: {log_uniform: [1500, 12000]}, ambient_fraction: [0.1, 0.5], direction_deg: [0, 60]}
  exposure_us: {log_uniform: [500, 4000]}
  defocus: {focus_distance_m: [1.0, 4.0], f_number: [2.8, 8]}
  motion: {speed_m_per_s: [0, 0.2], angular_speed_deg_per_s: [0, 10], instant_spacing_px: 0.5}
  camera_presets: [jhsm130bs_640x480, jhsm130bs_1280x1024]
  images:
    folders: [/usr/share/backgrounds, /usr/share/doc/opencv-doc/examples/data]
    # OpenCV's calibration chessboards (left*, right*, chessboard.png): no unlabelled
    # checkerboard in the background for the checkerboard detector to find.
    exclude: ["left*", "right*", "chessboard.png"]
    allow_outside_folder: true
    max_images: 256
  background: {distance_m: [3.5, 8], tilt_deg: [0, 30]}
  distractors: {count: [0, 3], size_m: [0.05, 0.3], aspect: [0.5, 2], distance_m: [0.3, 3],
                tilt_deg: [0, 60], occluding_fraction: 0.5}
frames_per_point: 1000
seed: 25
groups: none
save_images: true
save_exr: true
