# The error budget's lab: the paper lab preset (paper_lab.yaml, copied here source for
# source) and the arm's repeatability as a source of its own (the budget's experiment has no
# experiment-level arm_repeatability, so the ideal lab's arm is exact). The other experiments
# keep their own arm_repeatability and use paper_lab.yaml, which has no repeatability source.
#
# The lab preset: every error source of scene/lab.h on, with ONE set of
# values for every experiment and every paper camera (configs/cameras/jhsm130bs_*,
# ts4mcl_180m_25mm), fixed before any comparison with the paper. Where each value comes from,
# and which have no citation, is in docs/lab.md. An experiment names this file:
#   lab: ../lab/paper_lab.yaml
lab:
  # Zhang's method through cv::calibrateCamera on 15 views (OpenCV's calibration tutorial
  # asks for at least 10), a 10 x 7 board filling half the image width at the lens's focus
  # distance, tilted up to 30 deg; k3 fixed (a board does not constrain it).
  calibration: {views: 15, squares: [10, 7], board_fraction: 0.5, distance_m: 0,
                max_tilt_deg: 30, fix_k3: true, seed: 1}
  # A printed sheet 0.2 % off its nominal size: no measurement found (docs/lab.md).
  print_scale: {error: 0.002}
  # A sheet bowed by 0.5 mm across its width, with no waves: no measurement found.
  sheet: {bow_mm: 0.5, bow_axis_deg: 0, wave_amplitude_mm: 0, wave_period_mm: 50}
  # Illumination 10 % brighter on one side of the image than at the centre: no measurement.
  illumination: {gradient: 0.1, angle_deg: 30}
  # Light fall-off beyond the lens's cos^4: the one measured in this project,
  # configs/camera_models/opencv_left.yaml (ringsim camera fit on OpenCV's left*.jpg).
  vignetting: {k2: -0.437495571469591, k4: 0}
  # Hand-eye error 0.5 mm, 0.05 deg: the order of the residuals Zivid's hand-eye guide
  # expects for small robots ("sub-millimeter", "sub-degree"); docs/lab.md.
  hand_eye: {translation_mm: 0.5, rotation_deg: 0.05, seed: 1}
  # JPEG at libjpeg's default quality (cjpeg -quality, default 75).
  jpeg: {quality: 75}
  # Added after the lab runs of 2026-12-19/20 (docs/lab.md gives each magnitude's source).
  # The camera mount's vibration: 800 um/s rms floor velocity (the ISO workshop curve of the
  # generic vibration criteria) at 10 Hz is 13 um rms; on a 0.3 m post it rocks 0.0024 deg.
  vibration: {translation_sigma_mm: 0.013, rotation_sigma_deg: 0.0024}
  # Focus drift: an aluminium barrel (23 um/m/K) of the 25 mm lens warming by 5 K moves the
  # image distance by 2.9 um.
  focus_drift: {image_shift_sigma_um: 3}
  # Temporal noise beyond the sensor model: 2.5 DN, the read noise `ringsim camera fit`
  # measured on OpenCV's left*.jpg (configs/camera_models/opencv_left.yaml); no noise figure of
  # the paper's TS4MCL-180M was found.
  temporal_noise: {sigma_dn: 2.5}
  # The UR5e's pose repeatability, +/-0.03 mm (Universal Robots, UR5e technical
  # specifications, ISO 9283), as the sigma per axis; the paper's own arm: 0.03 mm, 0.003 deg.
  repeatability: {translation_sigma_mm: 0.03, rotation_sigma_deg: 0.003}
