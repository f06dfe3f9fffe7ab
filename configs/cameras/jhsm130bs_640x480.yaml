# The paper's 640 x 480 setting of the JHSM130Bs camera (section 5.7.1).
# Assumed (the paper states neither): the 5.2 um sensor of jhsm130bs_1280x1024.yaml read
# out with 2 x 2 binning over a centred 1280 x 960 window, i.e. 10.4 um effective pixels,
# behind the same 25 mm lens: fx = fy = 25 mm / 10.4 um = 2403.85 px; principal point at
# the centre, no distortion.
camera:
  width: 640
  height: 480
  fx: 2403.85
  fy: 2403.85
  cx: 319.5
  cy: 239.5
  distortion: [0, 0, 0, 0, 0]

# Optics and sensor: the 5.2 um sensor of jhsm130bs_1280x1024.yaml (all values ASSUMED, see
# there) with 2 x 2 binning. Four summed-and-averaged pixels behave as one EMVA pixel of
# 10.4 um pitch with 4x the full well, 2x the read noise (sqrt of 4 reads), 2x the DSNU, and
# a quarter of the gain (the average), so a bright white still fills the 10-bit range.
optics:
  focal_length_mm: 25
  f_number: 4
  focus_distance_m: 3.0
  pixel_pitch_um: 10.4
  psf: diffraction
  wavelength_nm: 550
  vignetting: cos4
  transmittance: 0.9
sensor:
  quantum_efficiency: 0.4
  full_well_e: 126400        # 4 x 31.6 ke-
  read_noise_e: 25.2         # 2 x 12.6 e-
  dark_current_e_per_s: 400  # 4 x 100 e-/s
  dsnu_e: 20
  prnu: 0.0075               # averaging four independent pixels halves the rms
  gain_dn_per_e: 0.008
  black_level_dn: 8
  bit_depth: 10
  output_bit_depth: 8
