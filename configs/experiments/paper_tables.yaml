# The paper's results (Yu et al., Sensors 2021, 21, 1829, section 5), transcribed from
# /work/shared/paper/000_ab96fbbff6ebe7f0.txt. Each row names the ringsim metric that is
# compared with it (validate/report.h PaperMetric) and the sweep points it is computed over
# (select: axis -> value). Families: ring, apriltag, aruco, checkerboard.
tables:
  - id: 2
    title: "Distance range of accurate identification [m] (67.5 mm markers, focus at 3 m)"
    # Compared only on a sweep like the paper's (validate/report.h SweepConditions): its
    # markers, its camera, and distances that reach past every range it reports.
    conditions: {size_mm: 67.5, camera: [2048, 2048], distance_m: [0.9, 6.1]}
    rows:
      - {label: Identification, metric: detection_range_m,
         paper: {ring: "1.7–5.8", apriltag: "1.3–6.1", aruco: "0.9–5.8", checkerboard: "1.1–4.3"}}
  - id: 3
    title: "Effective range of the exposure time [us]"
    rows:
      - {label: Low exposure, metric: exposure_low_us,
         paper: {ring: 400, apriltag: 100, aruco: 200, checkerboard: 100}}
      - {label: High exposure, metric: exposure_high_us,
         paper: {ring: 6600, apriltag: 3600, aruco: 4200, checkerboard: 3800}}
  - id: 4
    title: "Average processing time of a single marker image [s]"
    rows:
      - {label: Time, metric: time_s,
         paper: {ring: 0.077, apriltag: 1.581, aruco: 0.052, checkerboard: 1.347}}
  - id: 5
    title: "Maximum Euclidean distance (eq. 17) of repeatability errors, 2-4 m"
    rows:
      - {label: "Δt (0°) [mm]", metric: eq17_translation_max_mm, select: {yaw_deg: 0},
         paper: {ring: 3.99, apriltag: 13.56, aruco: 19.17, checkerboard: 33.43}}
      - {label: "Δr (0°) [deg]", metric: eq17_rotation_max_deg, select: {yaw_deg: 0},
         paper: {ring: 2.410, apriltag: 3.713, aruco: 4.205, checkerboard: 6.974}}
      - {label: "Δt (45°) [mm]", metric: eq17_translation_max_mm, select: {yaw_deg: 45},
         paper: {ring: 32.94, apriltag: 81.95, aruco: 93.23, checkerboard: 190.69}}
      - {label: "Δr (45°) [deg]", metric: eq17_rotation_max_deg, select: {yaw_deg: 45},
         paper: {ring: 1.915, apriltag: 4.798, aruco: 4.108, checkerboard: 6.651}}
  - id: 6
    title: "Relative error [%] of positioning at three resolutions (90 mm markers)"
    rows:
      - {label: "640 × 480 avg", metric: relative_pct_avg, select: {width_px: 640},
         paper: {ring: 0.43, apriltag: 1.31, aruco: 1.07, checkerboard: 1.35}}
      - {label: "640 × 480 max", metric: relative_pct_max, select: {width_px: 640},
         paper: {ring: 0.96, apriltag: 4.29, aruco: 4.80, checkerboard: 4.49}}
      - {label: "1280 × 1024 avg", metric: relative_pct_avg, select: {width_px: 1280},
         paper: {ring: 0.26, apriltag: 0.88, aruco: 0.64, checkerboard: 0.78}}
      - {label: "1280 × 1024 max", metric: relative_pct_max, select: {width_px: 1280},
         paper: {ring: 0.50, apriltag: 1.27, aruco: 1.84, checkerboard: 1.83}}
      - {label: "2048 × 2048 avg", metric: relative_pct_avg, select: {width_px: 2048},
         paper: {ring: 0.18, apriltag: 0.18, aruco: 0.39, checkerboard: 0.19}}
      - {label: "2048 × 2048 max", metric: relative_pct_max, select: {width_px: 2048},
         paper: {ring: 0.32, apriltag: 0.41, aruco: 0.60, checkerboard: 0.39}}
  - id: 7
    title: "Mean error [mm] of relative positions at three marker sizes (1280 × 1024)"
    rows:
      - {label: "67.5 mm", metric: relative_translation_mean_mm, select: {size_mm: 67.5},
         paper: {ring: 21.1, apriltag: 41.8, aruco: 62.0, checkerboard: 109.8}}
      - {label: "90 mm", metric: relative_translation_mean_mm, select: {size_mm: 90},
         paper: {ring: 6.8, apriltag: 19.5, aruco: 30.8, checkerboard: 32.2}}
      - {label: "126 mm", metric: relative_translation_mean_mm, select: {size_mm: 126},
         paper: {ring: 3.4, apriltag: 17.8, aruco: 7.0, checkerboard: 15.3}}
  - id: 8
    title: "Absolute error [mm] under position transformation (90 mm)"
    rows:
      - {label: "all positions avg", metric: relative_translation_mean_mm,
         paper: {ring: 4.1, apriltag: 14.9, aruco: 21.3, checkerboard: 24.7}}
  - id: 9
    title: "Positioning accuracy at greater distances: horizontal pairs (the right marker relative to the left), vertical pairs (the farther marker relative to the nearer)"
    rows:
      - {label: "horizontal abs. avg [mm]", metric: relative_translation_mean_mm, select: {yaw_deg: 0},
         experiment: sec5_7_4_distances, paper: {ring: 48.4, apriltag: 90.7, aruco: 111.8, checkerboard: 134.6}}
      - {label: "horizontal rel. avg [%]", metric: relative_translation_pct_avg, select: {yaw_deg: 0},
         experiment: sec5_7_4_distances, paper: {ring: 0.79, apriltag: 1.49, aruco: 1.83, checkerboard: 2.21}}
      - {label: "horizontal rel. max [%]", metric: relative_translation_pct_max, select: {yaw_deg: 0},
         experiment: sec5_7_4_distances, paper: {ring: 2.06, apriltag: 4.00, aruco: 4.25, checkerboard: 6.81}}
      - {label: "vertical abs. avg [mm]", metric: relative_translation_mean_mm, select: {yaw_deg: 0},
         experiment: sec5_7_4_vertical, paper: {ring: 101.9, apriltag: 258.5, aruco: 245.0, checkerboard: 284.0}}
      - {label: "vertical rel. avg [%]", metric: relative_translation_pct_avg, select: {yaw_deg: 0},
         experiment: sec5_7_4_vertical, paper: {ring: 1.67, apriltag: 4.24, aruco: 4.02, checkerboard: 4.66}}
      - {label: "vertical rel. max [%]", metric: relative_translation_pct_max, select: {yaw_deg: 0},
         experiment: sec5_7_4_vertical, paper: {ring: 4.42, apriltag: 7.16, aruco: 9.34, checkerboard: 15.95}}
  - id: 10
    title: "Errors of angle estimates [deg]"
    rows:
      - {label: "Pitch/Yaw avg", metric: rotation_mean_deg, select: {roll_deg: 0},
         paper: {ring: 2.807, apriltag: 4.011, aruco: 3.380, checkerboard: 6.933}}
      - {label: "Pitch/Yaw max", metric: rotation_max_deg, select: {roll_deg: 0},
         paper: {ring: 4.927, apriltag: 9.626, aruco: 5.157, checkerboard: 9.225}}
      - {label: "Roll avg", metric: rotation_mean_deg, select: {yaw_deg: 0},
         paper: {ring: 0.745, apriltag: 1.948, aruco: 0.573, checkerboard: 1.604}}
      - {label: "Roll max", metric: rotation_max_deg, select: {yaw_deg: 0},
         paper: {ring: 1.776, apriltag: 3.438, aruco: 1.490, checkerboard: 3.380}}
# Table 8's per-position rows (avg/max): 1: 3.4/8.0, 8.8/26.5, 29.0/74.4, 22.5/62.5;
# 2: 2.4/6.1, 14.2/46.7, 17.4/58.9, 23.8/79.0; 3: 3.8/10.7, 19.5/47.2, 7.9/17.1, 32.2/101.4;
# 4: 6.8/17.6, 17.0/52.7, 30.8/88.2, 20.1/58.3 (ring, apriltag, aruco, checkerboard). The row
# above is their mean over the four positions.

  # Figures 13 and 14 (section 5.6, ring only): the largest per-position mean |deviation| of
  # each axis from the group's first pose ("the maximum average errors of t_x, t_y ...").
  - id: 13
    title: "(Figure 13, section 5.6 text) largest mean |relative error| per axis during x/y moves"
    rows:
      - {label: "t_x at 2 m [mm]", metric: relative_tx_max_mm, select: {distance_m: 2}, paper: {ring: 0.92}}
      - {label: "t_y at 2 m [mm]", metric: relative_ty_max_mm, select: {distance_m: 2}, paper: {ring: 0.91}}
      - {label: "r_x at 2 m [deg]", metric: relative_rx_max_deg, select: {distance_m: 2}, paper: {ring: 0.692}}
      - {label: "r_y at 2 m [deg]", metric: relative_ry_max_deg, select: {distance_m: 2}, paper: {ring: 0.704}}
      - {label: "r_z at 2 m [deg]", metric: relative_rz_max_deg, select: {distance_m: 2}, paper: {ring: 0.296}}
      - {label: "t_x at 4 m [mm]", metric: relative_tx_max_mm, select: {distance_m: 4}, paper: {ring: 2.19}}
      - {label: "t_y at 4 m [mm]", metric: relative_ty_max_mm, select: {distance_m: 4}, paper: {ring: 3.04}}
      - {label: "r_x at 4 m [deg]", metric: relative_rx_max_deg, select: {distance_m: 4}, paper: {ring: 1.703}}
      - {label: "r_y at 4 m [deg]", metric: relative_ry_max_deg, select: {distance_m: 4}, paper: {ring: 1.468}}
      - {label: "r_z at 4 m [deg]", metric: relative_rz_max_deg, select: {distance_m: 4}, paper: {ring: 0.782}}
  - id: 14
    title: "(Figure 14, section 5.6 text) largest mean |relative t_z| along the optical axis, 2-4 m"
    rows:
      - {label: "t_z [mm]", metric: relative_tz_max_mm, paper: {ring: 9.44}}
  # Table 11: ratio of each marker's mean error to the Circular ring's. Each row names the
  # experiment whose summary gives the errors and the metric and points they are taken over;
  # `ringsim table11 --results DIR` divides each marker's figure by the ring's.
  - id: 11
    title: "Ratio of each marker's average error to the Circular ring's"
    rows:
      - {label: "5.5 translation 0°", experiment: sec5_5_repeatability, metric: relative_translation_mean_mm,
         select: {yaw_deg: 0}, paper: {ring: 1, apriltag: 3.4, aruco: 4.8, checkerboard: 8.4}}
      - {label: "5.5 translation 45°", experiment: sec5_5_repeatability, metric: relative_translation_mean_mm,
         select: {yaw_deg: 45}, paper: {ring: 1, apriltag: 2.5, aruco: 2.8, checkerboard: 5.8}}
      - {label: "5.7.1 translation low (640 × 480)", experiment: sec5_7_1_resolution, metric: translation_mean_mm,
         select: {width_px: 640}, paper: {ring: 1, apriltag: 3.0, aruco: 2.5, checkerboard: 3.1}}
      - {label: "5.7.1 translation medium (1280 × 1024)", experiment: sec5_7_1_resolution, metric: translation_mean_mm,
         select: {width_px: 1280}, paper: {ring: 1, apriltag: 3.4, aruco: 2.5, checkerboard: 3.0}}
      - {label: "5.7.1 translation high (2048 × 2048)", experiment: sec5_7_1_resolution, metric: translation_mean_mm,
         select: {width_px: 2048}, paper: {ring: 1, apriltag: 1, aruco: 2.2, checkerboard: 1.1}}
      - {label: "5.7.2 translation little (67.5 mm)", experiment: sec5_7_2_sizes, metric: relative_translation_mean_mm,
         select: {size_mm: 67.5}, paper: {ring: 1, apriltag: 2.0, aruco: 2.9, checkerboard: 5.2}}
      - {label: "5.7.2 translation medium (90 mm)", experiment: sec5_7_2_sizes, metric: relative_translation_mean_mm,
         select: {size_mm: 90}, paper: {ring: 1, apriltag: 2.9, aruco: 4.5, checkerboard: 4.7}}
      - {label: "5.7.2 translation big (126 mm)", experiment: sec5_7_2_sizes, metric: relative_translation_mean_mm,
         select: {size_mm: 126}, paper: {ring: 1, apriltag: 5.2, aruco: 2.1, checkerboard: 4.5}}
      - {label: "5.7.4 translation horizontal", experiment: sec5_7_4_distances, metric: relative_translation_mean_mm,
         paper: {ring: 1, apriltag: 1.9, aruco: 2.3, checkerboard: 2.8}}
      - {label: "5.7.4 translation vertical", experiment: sec5_7_4_vertical, metric: relative_translation_mean_mm,
         paper: {ring: 1, apriltag: 2.5, aruco: 2.4, checkerboard: 2.8}}
      - {label: "5.5 rotation 0°", experiment: sec5_5_repeatability, metric: relative_rotation_mean_deg,
         select: {yaw_deg: 0}, paper: {ring: 1, apriltag: 1.5, aruco: 1.7, checkerboard: 2.9}}
      - {label: "5.5 rotation 45°", experiment: sec5_5_repeatability, metric: relative_rotation_mean_deg,
         select: {yaw_deg: 45}, paper: {ring: 1, apriltag: 2.5, aruco: 2.1, checkerboard: 3.5}}
      - {label: "5.7.5 rotation pitch/yaw", experiment: sec5_7_5_angles, metric: rotation_mean_deg,
         select: {roll_deg: 0}, paper: {ring: 1, apriltag: 1.4, aruco: 1.2, checkerboard: 2.5}}
      - {label: "5.7.5 rotation roll", experiment: sec5_7_5_angles, metric: rotation_mean_deg,
         select: {yaw_deg: 0}, paper: {ring: 1, apriltag: 2.6, aruco: 0.8, checkerboard: 2.2}}
