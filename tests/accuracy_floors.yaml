# Floors of the accuracy CI (tests/accuracy_sweep_test.cc, `ctest -L accuracy`, and
# `ringsim gate --floors tests/accuracy_floors.yaml`; validate/gate.h has every key): the seeded
# sweep configs/experiments/accuracy_ci.yaml must stay within every line below. A change that
# makes a detector worse than a floor fails CI. Floors sit about 2-4x above what the detectors
# reached when the floor was set (ideal optics and sensor), so noise-free renders pass with
# room while a real regression (a lost sub-pixel refinement, a pose flip, a missed range) fails.
# Metrics: translation_mean_mm / rotation_mean_deg at the point with distance_m;
# keypoint_mean_px and false_positives over the whole sweep; detection_rate (min) over the
# points with distance in [from_m, to_m].
experiment: configs/experiments/accuracy_ci.yaml
floors:
  # Circular ring (default preset): sub-millimetre at 2 m on 1280 x 1024, 90 mm marker.
  - {detector: ring, metric: translation_mean_mm, distance_m: 2.0, max: 1.5}
  - {detector: ring, metric: rotation_mean_deg, distance_m: 2.0, max: 1.5}
  - {detector: ring, metric: keypoint_mean_px, max: 0.1}
  - {detector: ring, metric: detection_rate, from_m: 1.7, to_m: 5.8, min: 0.95}
  - {detector: ring, metric: false_positives, max: 0}
  - {detector: apriltag, metric: translation_mean_mm, distance_m: 2.0, max: 2.0}
  - {detector: apriltag, metric: keypoint_mean_px, max: 0.5}
  - {detector: apriltag, metric: detection_rate, from_m: 1.7, to_m: 5.8, min: 0.95}
  - {detector: apriltag, metric: false_positives, max: 0}
  - {detector: aruco, metric: translation_mean_mm, distance_m: 2.0, max: 8.0}
  - {detector: aruco, metric: keypoint_mean_px, max: 0.5}
  - {detector: aruco, metric: detection_rate, from_m: 1.7, to_m: 5.8, min: 0.95}
  - {detector: aruco, metric: false_positives, max: 0}
  - {detector: checkerboard, metric: translation_mean_mm, distance_m: 2.0, max: 8.0}
  - {detector: checkerboard, metric: keypoint_mean_px, max: 0.4}
  - {detector: checkerboard, metric: detection_rate, from_m: 1.7, to_m: 5.8, min: 0.95}
  - {detector: checkerboard, metric: false_positives, max: 0}
